"""Where campaigns live (analysis.rigdata.campaign): recorded campaigns are read where they are and never
written; simulated ones live in the simulator's own tree. Known answers built by hand."""

from __future__ import annotations

from pathlib import Path

import pytest

from analysis.rigdata.campaign import CampaignError, check_outputs_outside, resolve_campaign


def _recorded(tmp_path: Path) -> Path:
    camp = tmp_path / "lab" / "spring_1996"
    camp.mkdir(parents=True)
    (camp / "runs.tsv").write_text("run_id\tkind\n")
    return camp


def test_recorded_campaign_is_read_where_it_is(tmp_path):
    camp = _recorded(tmp_path)
    lay = resolve_campaign({"campaign": {"kind": "recorded", "path": str(camp)}})
    assert lay.recorded and lay.name == "spring_1996" and lay.raw == camp
    # the default simulated campaign's name, merged in by --config, does not rename a recorded campaign
    assert (
        resolve_campaign({"campaign": {"kind": "recorded", "name": "thesis", "path": str(camp)}}).name == "spring_1996"
    )
    assert lay.run_sheet == camp / "runs.tsv" and lay.truth is None


def test_simulated_campaign_lives_in_the_simulator_tree(tmp_path):
    lay = resolve_campaign(
        {
            "campaign": {"kind": "simulated", "name": "ci"},
            "simulated_dir": "data/simulated",
            "simulation": {"campaigns_dir": "config/campaigns"},
        },
        root=tmp_path,
    )
    assert not lay.recorded
    assert lay.raw == tmp_path / "data/simulated/ci/raw" and lay.truth == tmp_path / "data/simulated/ci/truth"
    assert lay.run_sheet == tmp_path / "config/campaigns/ci.tsv"


@pytest.mark.parametrize(
    "spec,match",
    [
        ({"kind": "recorded"}, "campaign.path"),
        ({"kind": "recorded", "path": "/no/such/folder"}, "no folder /no/such/folder"),
        (
            {"kind": "measured", "name": "x"},
            r"campaign.kind': expected one of \['simulated', 'recorded'\], found 'measured'",
        ),
        ({"kind": "simulated"}, "campaign.name"),
        ({"name": "ci"}, r"campaign.kind': expected one of \['simulated', 'recorded'\], found None"),  # no default kind
    ],
)
def test_bad_campaign_specs_are_named(spec, match):
    with pytest.raises(CampaignError, match=match):
        resolve_campaign({"campaign": spec})


def test_recorded_campaign_without_run_sheet(tmp_path):
    camp = tmp_path / "c"
    camp.mkdir()
    with pytest.raises(CampaignError, match=r"runs.tsv: file: expected the run sheet"):
        resolve_campaign({"campaign": {"kind": "recorded", "path": str(camp)}})


@pytest.mark.parametrize(
    "out,refused",
    [
        ("reports/index.html", False),
        ("data/interim/spring_1996/{run}.h5", False),
        ("lab/spring_1996/runs.tsv", True),  # overwrites the lab's run sheet
        ("lab/spring_1996/interim/{run}.h5", True),  # a folder inside the campaign
        ("lab/{campaign}/{run}.h5", True),  # a pattern that can expand into the campaign
        ("lab/spring_1996_processed/x.h5", False),  # a sibling with a common name prefix is fine
        ("lab/spring_1996/../spring_1996/x.h5", True),  # resolved, not compared as text
    ],
)
def test_outputs_inside_a_recorded_campaign_are_refused(tmp_path, monkeypatch, out, refused):
    _recorded(tmp_path)
    monkeypatch.chdir(tmp_path)
    lay = resolve_campaign({"campaign": {"kind": "recorded", "path": "lab/spring_1996"}})
    if refused:
        with pytest.raises(CampaignError, match="inside the recorded campaign lab/spring_1996"):
            check_outputs_outside(lay, [out])
    else:
        check_outputs_outside(lay, [out])


def test_a_simulated_campaign_without_a_simulation_section_is_a_named_error():
    with pytest.raises(CampaignError, match="'ci' is simulated, but the config has no 'simulation' section"):
        resolve_campaign({"campaign": {"kind": "simulated", "name": "ci"}, "simulated_dir": "data/simulated"})


def test_simulated_campaigns_are_not_restricted(tmp_path):
    # simulated_dir as validate_config fills it in (its schema default) for a config without it
    cfg = {"campaign": {"kind": "simulated", "name": "ci"}, "simulated_dir": "data/simulated"}
    cfg["simulation"] = {"campaigns_dir": "config/campaigns"}  # a required key of the simulation schema
    lay = resolve_campaign(cfg, root=tmp_path)
    assert lay.run_sheet == tmp_path / "config" / "campaigns" / "ci.tsv"
    check_outputs_outside(lay, [str(lay.raw / "{run}" / "manifest.yaml")])
