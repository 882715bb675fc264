"""The cluster profile's per-rule resources (benchmarks/slurm_resources.py): the rule, the file mapping, the profile.

Numbers are checked against hand calculations of the rule stated in the script's docstring (safety factors and
floors), not against the script's own output; the committed profile is checked to be the rendering of the
committed measurements, and its rule names against the rules the workflow defines.
"""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
SPEC = importlib.util.spec_from_file_location("slurm_resources", ROOT / "benchmarks" / "slurm_resources.py")
sr = importlib.util.module_from_spec(SPEC)
sys.modules["slurm_resources"] = sr  # dataclasses look their module up there
SPEC.loader.exec_module(sr)

HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def _bench(path: Path, rows: list[tuple[str, str, str]]) -> Path:
    """A benchmark TSV as Snakemake writes it, with (s, max_rss, cpu_time) per row."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER + "".join(f"{s}\t0:00:01\t{rss}\t1\t1\t1\t0\t0\t50\t{cpu}\n" for s, rss, cpu in rows))
    return path


def _m(rss, s, ratio=None, threads=1):
    return sr.Measured(
        rule="r",
        members=("r",),
        jobs=1,
        threads=threads,
        max_rss_mb=rss,
        max_s=s,
        max_cpu_time_s=None,
        max_cpu_ratio=ratio,
        source="t",
    )


def test_rule_above_the_floors():
    # 700 MB x 1.5 = 1050 MB -> next multiple of 256 = 1280; 400 s x 3 = 1200 s = 20 min; 1.6 cores -> 2 CPUs
    assert sr.resources(_m(700.0, 400.0, ratio=1.6)) == {"mem_mb": 1280, "runtime": 20, "cpus_per_task": 2}
    # 2000 MB x 1.5 = 3000 -> 3072 (12 x 256); 1000 s x 3 / 60 = 50 min exactly (no extra minute)
    assert sr.resources(_m(2000.0, 1000.0)) == {"mem_mb": 3072, "runtime": 50, "cpus_per_task": 1}


def test_rule_floors_and_declared_threads():
    # 150 MB x 1.5 = 225 < 1 GB floor; 2 s x 3 < 10 min floor; unknown RSS -> the floor
    assert sr.resources(_m(150.0, 2.0)) == {"mem_mb": 1024, "runtime": 10, "cpus_per_task": 1}
    assert sr.resources(_m(None, 2.0))["mem_mb"] == 1024
    # a 1.2-core job stays on one CPU (slack 0.25); declared threads are never reduced
    assert sr.resources(_m(100.0, 60.0, ratio=1.2))["cpus_per_task"] == 1
    assert sr.resources(_m(100.0, 60.0, ratio=0.9, threads=4))["cpus_per_task"] == 4


def test_summarize_takes_the_maximum_and_skips_na(tmp_path):
    a = _bench(tmp_path / "a.tsv", [("10.0", "300.5", "9.0"), ("12.0", "NA", "11.5")])
    b = _bench(tmp_path / "b.tsv", [("3.0", "410.0", "5.9")])  # 3 s: too short for its CPU ratio to count
    m = sr.summarize("rule_x", 1, [a, b], "ci@abc")
    assert (m.jobs, m.max_rss_mb, m.max_s, m.max_cpu_time_s) == (3, 410.0, 12.0, 11.5)
    assert m.max_cpu_ratio == pytest.approx(max(9.0 / 10.0, 11.5 / 12.0))


def test_bad_benchmark_cell_names_file_and_column(tmp_path):
    bad = _bench(tmp_path / "bad.tsv", [("1.0", "12x", "1.0")])
    with pytest.raises(ValueError, match=r"bad\.tsv: column 'max_rss': not a number: '12x'"):
        sr.read_benchmark(bad)


def test_most_specific_pattern_wins():
    from snakemake.io import regex_from_filepattern

    pats = {
        rule: (p, re.compile(regex_from_filepattern(p)))
        for rule, p in {
            "sysid_fit": "b/sysid/fit_{point}.tsv",
            "sysid_fit_measured": "b/sysid/fit_measured_{name}.tsv",
            "sysid_fit_campaign": "b/sysid/fit_campaign.tsv",
        }.items()
    }
    files = [
        "b/sysid/fit_d19_0.500.tsv",
        "b/sysid/fit_measured_lab.tsv",
        "b/sysid/fit_campaign.tsv",
        "b/other/stale_rule.tsv",
    ]
    assert sr.assign_rules(files, pats) == {
        "sysid_fit": ["b/sysid/fit_d19_0.500.tsv"],
        "sysid_fit_measured": ["b/sysid/fit_measured_lab.tsv"],
        "sysid_fit_campaign": ["b/sysid/fit_campaign.tsv"],
    }


def test_family_of_per_batch_rules():
    batches = ["noise__00", "d19_stall-0.4pct_DF__00", "stall__00"]
    assert sr.family_of("processing_batch_noise__00", batches) == "processing_batch"
    assert sr.family_of("simulate_batch_d19_stallm0_4pct_DF__00", batches) == "simulate_batch"
    assert sr.family_of("processing_calibration", batches) == "processing_calibration"
    assert sr.family_of("stall__00", batches) == "stall__00"  # nothing left of the name: not a family member


def test_collect_from_a_run_dir(tmp_path):
    """A tiny workflow run dir: files matched to rules through the parsed Snakefile, per-batch rules measured as one
    family listed under every batch name of both campaigns, local rules left out."""
    (tmp_path / "Snakefile").write_text(
        textwrap.dedent("""
        localrules: gather
        BATCHES = {"a__00": 1, "b+1__00": 2} if config["campaign"]["name"] == "ci" else {"c__00": 1}
        rule all:
            input: "out/all.txt"
        for _b in BATCHES:
            rule:
                name: "batch_" + _b.replace("+", "p")
                output: f"out/batch_{_b}.txt"
                benchmark: f"logs/batch_{_b}.tsv"
                shell: "touch {output}"
        rule fit:
            output: "out/fit_{p}.txt"
            threads: 2
            benchmark: "benchmarks/results/fit_{p}.tsv"
            shell: "touch {output}"
        rule fit_campaign:
            output: "out/campaign.txt"
            benchmark: "benchmarks/results/fit_campaign.tsv"
            shell: "touch {output}"
        rule gather:
            output: "out/all.txt"
            benchmark: "logs/gather.tsv"
            shell: "touch {output}"
    """)
    )
    _bench(tmp_path / "benchmarks/results/fit_a.tsv", [("20.0", "500.0", "38.0")])
    _bench(tmp_path / "benchmarks/results/fit_b.tsv", [("30.0", "450.0", "30.0")])
    _bench(tmp_path / "benchmarks/results/fit_campaign.tsv", [("100.0", "800.0", "99.0")])
    _bench(tmp_path / "logs/batch_a__00.tsv", [("700.0", "300.0", "650.0")])
    _bench(tmp_path / "logs/batch_b+1__00.tsv", [("100.0", "900.0", "90.0")])
    _bench(tmp_path / "logs/gather.tsv", [("1.0", "100.0", "1.0")])
    got = {m.rule: m for m in sr.collect(tmp_path, campaign="ci", campaigns=["ci", "thesis"])}
    assert sorted(got) == ["batch", "fit", "fit_campaign"]
    assert (got["fit"].jobs, got["fit"].threads, got["fit"].max_rss_mb, got["fit"].max_s) == (2, 2, 500.0, 30.0)
    assert got["batch"].members == ("batch_a__00", "batch_bp1__00", "batch_c__00")
    assert (got["batch"].jobs, got["batch"].max_rss_mb, got["batch"].max_s) == (2, 900.0, 700.0)
    # 900 MB x 1.5 = 1350 -> 1536 (6 x 256); 700 s x 3 = 35 min
    assert sr.resources(got["batch"]) == {"mem_mb": 1536, "runtime": 35, "cpus_per_task": 1}
    # 800 MB x 1.5 = 1200 -> 1280; 100 s x 3 = 5 min < 10 min floor
    assert sr.resources(got["fit_campaign"]) == {"mem_mb": 1280, "runtime": 10, "cpus_per_task": 1}
    # rendered: every member gets the family's numbers, and Snakemake's profile parser reads them so
    from snakemake.profiles import ProfileConfigFileParser

    prof = tmp_path / "config.yaml"
    prof.write_text("executor: slurm\n" + sr.render_block(list(got.values())))
    with open(prof) as fh:
        args = ProfileConfigFileParser().parse(fh)["set-resources"]
    assert "batch_c__00:mem_mb=1536" in args and "batch_bp1__00:runtime=35" in args and "fit:cpus_per_task=2" in args


def test_committed_profile_is_the_rendering_of_measured_tsv():
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "slurm_resources.py"), "--check"], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr


def test_profile_parses_and_names_existing_rules():
    """Snakemake's profile parser accepts the file; every set-resources rule is a rule of the workflow."""
    from snakemake.profiles import ProfileConfigFileParser

    path = ROOT / "workflow" / "profiles" / "slurm" / "config.yaml"
    with open(path) as fh:
        parsed = ProfileConfigFileParser().parse(fh)
    assert parsed["executor"] == "slurm"
    raw = yaml.safe_load(path.read_text())
    texts = [f.read_text() for f in (ROOT / "workflow" / "rules").glob("*.smk")]
    # a rule of the workflow: `rule NAME:`, or a per-batch family whose name prefix is a string in the rule files
    defined = {m.group(1) for t in texts for m in re.finditer(r"^\s*rule (\w+):", t, re.M)}
    defined |= {m.group(1) for t in texts for m in re.finditer(r"[\"'](\w+)[\"']", t)}
    families = [m.rule for m in sr.read_measured(sr.MEASURED)]
    stale = sorted(set(families) - defined)
    assert not stale, f"measured.tsv names rules the workflow no longer has: {stale} (re-derive the profile)"
    for rule, res in (raw.get("set-resources") or {}).items():
        assert set(res) == {"mem_mb", "runtime", "cpus_per_task"}, rule
        assert res["mem_mb"] >= sr.MEM_FLOOR_MB and res["runtime"] >= sr.RUNTIME_FLOOR_MIN, rule


def test_collect_refuses_a_run_of_served_jobs(tmp_path):
    """Benchmark files of jobs forked from the warm job server measure only the client (~20 MB): the profile's
    memory would be a fraction of what a SLURM job (no server there) needs, so such a run is refused, saying why."""
    (tmp_path / "Snakefile").write_text(
        textwrap.dedent("""
        rule fit:
            output: "out/fit_{p}.txt"
            benchmark: "benchmarks/results/fit_{p}.tsv"
            shell: "touch {output}"
    """)
    )
    _bench(tmp_path / "benchmarks/results/fit_a.tsv", [("20.0", "21.5", "0.1")])
    with pytest.raises(ValueError, match="STALLSCOPE_JOBSERVER=0"):
        sr.collect(tmp_path, campaign="ci", campaigns=["ci"])
