"""stallscope installed like any package (issue 14): build the wheel, install it into a fresh virtual environment,
and run the command line from a folder outside the checkout.

* The wheel is built offline from a copy of the sources (``pyproject.toml``, ``README.md``, ``analysis/`` with
  its resource links, and the linked ``config/compressors``, ``config/rigs``, ``workflow/schemas``), with
  ``pip wheel --no-deps --no-build-isolation`` (setuptools >= 77 comes with the ``test`` extra).
* The fresh environment is ``python -m venv --without-pip``; the wheel is installed into it by this interpreter's
  pip (``pip --python``). Its dependencies (numpy, scipy, ...) are not downloaded again: a ``.pth`` file puts this
  interpreter's site-packages *after* the new environment's own (``--system-site-packages`` would not do, since
  the test interpreter is itself a virtual environment whose base has no numpy). A ``.pth`` entry adds a folder
  to ``sys.path`` without running that folder's own ``.pth`` files, so the checkout's editable install stays out;
  the test checks that ``analysis`` is imported from the new environment.
"""

from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import tomllib
import zipfile
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


def _sh(cmd, cwd, env=None, timeout=120):
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{' '.join(map(str, cmd))}\nstdout:\n{r.stdout}\nstderr:\n{r.stderr}"
    return r


def _copy_sources(dst: Path) -> None:
    """What the wheel is built from: the project metadata, the package and the folders its resources link to."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    dst.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(REPO / name, dst / name)
    shutil.copytree(REPO / "analysis", dst / "analysis", symlinks=True, ignore=ignore)
    from analysis.resources import MIRRORS

    for target in MIRRORS.values():
        shutil.copytree(REPO / target, dst / target, ignore=ignore)


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    st = tuple(int(v) for v in version("setuptools").split(".")[:2])
    if st < (77, 0):
        pytest.fail(
            f"setuptools {version('setuptools')} in {sys.prefix}: the wheel build needs setuptools >= 77 "
            f"(license = \"MIT\"); install the test extra: pip install -e '.[test]'"
        )
    root = tmp_path_factory.mktemp("wheel")
    src, dist, venv, work = root / "src", root / "dist", root / "venv", root / "elsewhere"
    _copy_sources(src)
    _sh(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", dist, src],
        cwd=root,
        timeout=300,
    )
    (wheel,) = dist.glob("stallscope-*.whl")
    _sh([sys.executable, "-m", "venv", "--without-pip", venv], cwd=root)
    py = venv / "bin" / "python"
    _sh(
        [sys.executable, "-m", "pip", "--python", py, "install", "--no-deps", "--no-index", "-q", wheel],
        cwd=root,
        timeout=300,
    )
    purelib = Path(
        _sh([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], cwd=root).stdout.strip()
    )
    deps = [p for p in site.getsitepackages() if Path(p).is_dir()]
    (purelib / "zz_stallscope_test_deps.pth").write_text("\n".join(deps) + "\n")
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["MPLBACKEND"] = "Agg"
    return {
        "wheel": wheel,
        "venv": venv,
        "py": py,
        "bin": venv / "bin" / "stallscope",
        "work": work,
        "env": env,
        "purelib": purelib,
    }


def test_wheel_ships_the_run_time_files(installed):
    from analysis.resources import MIRRORS

    with zipfile.ZipFile(installed["wheel"]) as z:
        names = set(z.namelist())
        for folder, repo_folder in MIRRORS.items():
            for f in sorted((REPO / repo_folder).glob("*.yaml")):
                member = f"analysis/resources/{folder}/{f.name}"
                assert member in names, f"{member} missing from {installed['wheel'].name}"
                assert z.read(member) == f.read_bytes(), f"{member} differs from {f}"


def test_installed_package_is_the_wheel_not_the_checkout(installed):
    r = _sh(
        [
            installed["py"],
            "-c",
            "import analysis, analysis.resources as r; print(analysis.__file__); "
            "print(r.default_compressor()); print(r.schema('config'))",
        ],
        cwd=installed["work"],
        env=installed["env"],
    )
    for line in r.stdout.split():
        path = Path(line).resolve()
        assert path.is_relative_to(installed["purelib"].resolve()), f"{path} is not inside the fresh environment"
        assert not path.is_relative_to(REPO), path


def test_help_and_version(installed):
    r = _sh([installed["bin"], "--help"], cwd=installed["work"], env=installed["env"])
    for sub in ("model", "simulate", "fit"):
        assert sub in r.stdout
    expected = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]
    r = _sh([installed["bin"], "--version"], cwd=installed["work"], env=installed["env"])
    assert r.stdout.strip() == f"stallscope {expected}"


def test_model_stall_point_from_elsewhere(installed):
    """The packaged default compressor (Table 3.2): uniform flow stalls just left of the peak of psi(phi)."""
    r = _sh([installed["bin"], "model", "stall-point", "--json"], cwd=installed["work"], env=installed["env"])
    out = json.loads(r.stdout)
    assert out["compressor"].startswith("MIT three-stage")
    # the peak of the compressor's cubic characteristic, from the repository's file (not through the model code)
    import yaml

    psi = yaml.safe_load((REPO / "config/compressors/mit_three_stage.yaml").read_text())["characteristics"]["psi"]
    crit = np.roots(np.polyder(psi))  # highest power first (numpy.polyval order, as the file says)
    peak = float(np.real(crit[np.isreal(crit) & (np.real(crit) > 0.3) & (np.real(crit) < 0.7)][0]))
    assert 0.95 * peak < out["stall_flow_coefficient"] < peak
    assert abs(out["neutral_eigenvalue"][0]) < 1e-5  # neutrally stable
    print(
        f"installed stall-point: phi_stall = {out['stall_flow_coefficient']:.5f} (peak of psi {peak:.5f}), "
        f"lambda = {out['neutral_eigenvalue']}"
    )


def test_fit_an_frd_file_from_elsewhere(installed):
    """An FRD written as docs/frd-format.md says: two co-rotating and one counter-rotating pole recovered."""
    poles = np.array([-0.05 + 0.33j, -0.20 + 1.10j, -0.15 - 0.70j])
    residues = np.array([0.8 - 0.1j, 0.3 + 0.2j, 0.2 + 0.0j])
    w = np.linspace(-3.0, 3.0, 121)
    g = (residues[:, None] / (1j * w[None, :] - poles[:, None])).sum(axis=0)
    frd = installed["work"] / "g11.npz"
    meta = {"harmonics": [1], "frequency_unit": "rotor frequencies", "input_unit": "rad"}
    np.savez(frd, frequency=w, response=g[None, None, :], std=np.full((1, 1, w.size), 1e-3), metadata=json.dumps(meta))
    out_json = installed["work"] / "fit.json"
    r = _sh(
        [installed["bin"], "fit", frd.name, "--orders", "1-6", "--strictly-proper", "--json", out_json.name],
        cwd=installed["work"],
        env=installed["env"],
    )
    assert "poles" in r.stdout
    fit = json.loads(out_json.read_text())
    got = np.array([complex(*p) for p in fit["poles"]])
    assert fit["order"] == 3
    assert max(np.min(np.abs(got - p)) for p in poles) < 1e-6
    print(f"installed fit: order {fit['order']}, poles {np.round(np.sort_complex(got), 6)}")
