"""``snakemake --report report.zip`` of the ``ci`` campaign: every catalogued product under its chapter.

Read from the archive itself, the way Snakemake 9's HTML reporter lays it out
(``snakemake/report/html_reporter``): ``<stem>/report.html`` holds two inline scripts, ``var categories = {...};``
(category name -> subcategory name -> list of result paths, relative to the working folder) and
``var results = {...};`` (result path -> ``data_uri``, the file's place in the archive relative to ``<stem>/``,
``data/raw/<id>/<filename>``). The expectation comes from the catalog (``workflow/report/catalog/*.yaml``) and
the chapter titles (``workflow/report/chapters.yaml``), not from the marks that ``report_product`` makes of them:
a catalogued product file that the run wrote must be in the archive, byte for byte, filed under the title of its
entry's chapter, in a subcategory naming its entry.
"""

from __future__ import annotations

import hashlib
import json
import re
import zipfile

import pytest

from analysis.report.catalog import label_of, load_catalog, load_chapters

pytestmark = pytest.mark.xdist_group("workflow")


def _script_json(html: str, name: str):
    """The JSON value of ``<script id="<name>"> var <name> = ...; </script>`` in the report page."""
    m = re.search(rf'<script id="{name}">\s*var {name} = (.*?);\s*</script>', html, flags=re.S)
    assert m, f"report.html has no 'var {name} = ...;' script (Snakemake's report layout changed?)"
    return json.loads(m.group(1))


@pytest.fixture(scope="module")
def archive(ci_report_zip):
    zip_path, proc, reports = ci_report_zip
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert zip_path.is_file(), f"snakemake --report wrote no {zip_path}"
    with zipfile.ZipFile(zip_path) as z:
        names = set(z.namelist())
        stem = zip_path.stem
        page = z.read(f"{stem}/report.html").decode()
        categories, results = _script_json(page, "categories"), _script_json(page, "results")
        data = {
            path: z.read(f"{stem}/{r['data_uri']}") for path, r in results.items() if f"{stem}/{r['data_uri']}" in names
        }
    return {
        "work": zip_path.parent,
        "stem": stem,
        "names": names,
        "categories": categories,
        "results": results,
        "data": data,
        "reports": reports,
    }


def _expected(archive: dict) -> dict[str, set[str]]:
    """Catalogued product files the run wrote (path relative to the working folder) -> their possible chapter titles.

    From the fixture's snapshot of ``reports/`` taken when the archive was made (later tests reuse the folder)."""
    work = archive["work"]
    titles = {c["key"]: c["title"] for c in load_chapters(work / "workflow" / "report" / "chapters.yaml")}
    expected: dict[str, set[str]] = {}
    for e in load_catalog(work / "workflow" / "report" / "catalog"):
        for f in e["files"]:
            rel = f"reports/{f}"
            if rel in archive["reports"]:
                expected.setdefault(rel, set()).add(titles[e["chapter"]])
    return expected


def test_every_catalogued_product_is_in_the_archive(archive):
    expected = _expected(archive)
    assert len(expected) >= 40, f"only {len(expected)} catalogued product files after the ci run"
    missing = sorted(set(expected) - set(archive["results"]))
    assert not missing, f"{len(missing)} catalogued products not in the report: {missing}"
    absent = sorted(p for p in expected if p not in archive["data"])
    assert not absent, f"listed in report.html but their file is not in the archive: {absent}"
    differ = sorted(p for p in expected if hashlib.sha256(archive["data"][p]).hexdigest() != archive["reports"][p])
    assert not differ, f"archived copy differs from the product file: {differ}"


def test_every_product_is_filed_under_its_chapter(archive):
    expected = _expected(archive)
    chapter_titles = {c["title"] for c in load_chapters(archive["work"] / "workflow" / "report" / "chapters.yaml")}
    unknown = sorted(set(archive["categories"]) - chapter_titles)
    assert not unknown, f"report categories that are not chapter titles of chapters.yaml: {unknown}"
    filed = {
        path: (cat, sub) for cat, subs in archive["categories"].items() for sub, paths in subs.items() for path in paths
    }
    wrong = {
        p: filed.get(p, (None, None))[0]
        for p, titles in expected.items()
        if filed.get(p, (None, None))[0] not in titles
    }
    assert not wrong, f"products filed under the wrong chapter (expected {{path: category}}): {wrong}"
    # the subcategory names the product (thesis label or id) of an entry that lists the file
    entries = load_catalog(archive["work"] / "workflow" / "report" / "catalog")
    by_file: dict[str, list[str]] = {}
    for e in entries:
        for f in e["files"]:
            by_file.setdefault(f"reports/{f}", []).append(label_of(e["id"]))
    misnamed = {p: filed[p][1] for p in expected if not any(filed[p][1].startswith(f"{lab}:") for lab in by_file[p])}
    assert not misnamed, f"subcategory does not name the product: {misnamed}"


def test_report_holds_only_catalogued_products(archive):
    """No uncatalogued output slipped into the report (every mark comes from the catalog)."""
    entries = load_catalog(archive["work"] / "workflow" / "report" / "catalog")
    catalogued = {f"reports/{f}" for e in entries for f in e["files"]}
    extra = sorted(set(archive["results"]) - catalogued)
    assert not extra, f"report results not in the catalog: {extra}"
