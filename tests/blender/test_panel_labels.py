"""No label of the Infer tab is cut at the sidebar's default width (issue 20): every panel drawn
in a windowed Blender under Xvfb, its layout read back with UILayout.introspect() and each text
measured with the UI font against the share of the sidebar its button gets (panel_fit.py).
The rows of the panel before its sub-panels, cut at this width in the real UI, must be caught."""
import json
import re

import pytest

from conftest import run_windowed
from panel_fit import cut_texts, layout_width


@pytest.fixture(scope="module")
def measured(addon, addon_zip):
    out = run_windowed("panel_labels_inner.py", [], addon, addon_zip, timeout=180)
    m = re.search(r"LABELS-RESULT (.*)", out)
    assert m, out[-3000:]
    r = json.loads(m.group(1))
    assert r.get("tree"), "the probe panel was never drawn: %s" % out[-2000:]
    return r


def panel_cuts(r):
    widths = r["text_widths"]
    width = layout_width(r["region_width"], r["ui_scale"])
    root = r["tree"][0]
    assert len(root["items"]) == len(r["panels"])
    return {name: cut_texts(item, width, widths.__getitem__, r["ui_scale"]) for name, item in zip(r["panels"], root["items"])}


def test_no_label_of_the_infer_tab_is_cut_at_the_default_width(measured):
    cuts = panel_cuts(measured)
    assert {"INFERMOD_PT_main", "INFERMOD_PT_reconstruct", "INFERMOD_PT_generate", "INFERMOD_PT_pile"} <= set(cuts)
    assert measured["region_width"] > 150, "the sidebar was not open at its default width"
    ours = {name: c for name, c in cuts.items() if name != "old" and c}
    assert not ours, "cut at a %d px sidebar: %s" % (measured["region_width"], ours)


def test_the_measure_catches_the_labels_the_old_panel_cut(measured):
    cut = {t for texts, _, _ in panel_cuts(measured)["old"] for t in texts}
    assert "Reconstruct (active point cloud)" in cut
    assert any(t.startswith("Max Objects") for t in cut)
    assert not any(t.startswith("Ring") for t in cut)
