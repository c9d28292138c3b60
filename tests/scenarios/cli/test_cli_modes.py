"""`vsi modes` through `scenarios.cli.main.main`, and the frequency-table scenario end to end."""

import json

import pytest

from scenarios.cli.main import SUBCOMMANDS, main
from scenarios.thesis import frequency_tables


def test_modes_default_structure_writes_json_and_plot(tmp_path, capsys):
    out_json = tmp_path / "modes.json"
    code = main(["modes", "--n-modes", "7", "--json", str(out_json), "--out", str(tmp_path / "plots")])
    assert code == 0
    text = capsys.readouterr().out
    assert "table_4_2_viaduct_3_bay" in text and "dominant" in text
    data = json.loads(out_json.read_text(encoding="utf-8"))
    assert data["structure"] == "table_4_2_viaduct_3_bay"
    freqs = [m["frequency_hz"] for m in data["modes"]]
    # Table 4.3, 3-bay frame (present work): 0.4256 ... 3.2408 Hz.
    assert freqs == pytest.approx([0.4256, 1.7709, 2.0219, 2.4501, 3.0644, 3.1410, 3.2408], rel=5e-4)
    assert data["modes"][0]["dominant"] == "sway" and data["modes"][1]["dominant"] == "deck"
    for m in data["modes"]:
        assert m["horizontal"] + m["vertical"] == pytest.approx(1.0)
    assert (tmp_path / "plots" / "table_4_2_viaduct_3_bay_modes.png").stat().st_size > 10_000


def test_modes_from_a_toml_file(tmp_path, capsys):
    path = tmp_path / "beam.toml"
    path.write_text(
        'kind = "simply_supported_beam"\nlength = 25.0\nelement_size = 2.5\n'
        "[section]\nE = 2.87e9\nA = 8.7\nI = 2.9\nm = 2303.0\n",
        encoding="utf-8",
    )
    out_json = tmp_path / "beam.json"
    assert main(["modes", str(path), "--n-modes", "3", "--no-plots", "--json", str(out_json)]) == 0
    data = json.loads(out_json.read_text(encoding="utf-8"))
    assert data["structure"] == "beam"
    # Table 3.1 (Neves et al. 2012): ω1 = 30.02 rad/s.
    assert data["modes"][0]["omega_rad_s"] == pytest.approx(30.02, abs=0.01)
    assert "plot" not in data


def test_modes_by_name_lumped_sparse(tmp_path, capsys):
    assert main(["modes", "--name", "section_5_1_cracked_frame_2_bay", "--n-modes", "2", "--no-plots",
                 "--mass", "lumped", "--method", "sparse"]) == 0
    assert "section_5_1_cracked_frame_2_bay" in capsys.readouterr().out


def test_modes_list(capsys):
    assert main(["modes", "--list"]) == 0
    out = capsys.readouterr().out
    assert "neves_beam" in out and "table_4_2_viaduct_3_bay" in out


@pytest.mark.parametrize(
    ("toml", "pattern"),
    [
        ('kind = "frame"\nbays = 0\nbay_length = 25.0\nstoreys = 1\nstorey_height = 25.0\nelement_size = 5.0\n'
         "[section]\nE = 2.87e9\nA = 8.7\nI = 2.9\nm = 1.2e4\n", "bays must be an integer >= 1, got 0"),
        ('name = "section_5_1_frame_1_bay"\n[[cracks]]\npoint = 11\ndepth_ratio = 1.2\n', "depth_ratio.*got 1.2"),
        ('name = "neves_beam"\nelement_size = -2.0\n', "element_size must be a finite number > 0, got -2.0"),
    ],
)
def test_modes_bad_file_reports_field_and_value(tmp_path, capsys, toml, pattern):
    path = tmp_path / "bad.toml"
    path.write_text(toml, encoding="utf-8")
    assert main(["modes", str(path), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vsi modes: error: ") and str(path) in err
    assert pytest.importorskip("re").search(pattern, err)


def test_modes_bad_options(tmp_path, capsys):
    assert main(["modes", "--name", "no_such_frame", "--no-plots"]) == 2
    assert "'no_such_frame' is unknown" in capsys.readouterr().err
    assert main(["modes", "--name", "neves_beam", "--n-modes", "0", "--no-plots"]) == 2
    assert "--n-modes must be an integer >= 1, got 0" in capsys.readouterr().err
    assert main(["modes", "--name", "neves_beam", "--n-modes", "500", "--no-plots"]) == 2
    assert "exceeds the 30 free DOFs" in capsys.readouterr().err
    assert main(["modes", str(tmp_path / "missing.toml"), "--no-plots"]) == 2
    assert "missing.toml" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["modes", "x.toml", "--name", "neves_beam"])  # mutually exclusive: argparse exits


def test_registry_lists_modes():
    assert SUBCOMMANDS["modes"] == "scenarios.cli.modes"


def test_frequency_tables_json_mirrors_the_reference(tmp_path, capsys):
    out_json = tmp_path / "freq.json"
    result = frequency_tables.run(json_path=out_json, out_dir=None, verbose=False)
    data = json.loads(out_json.read_text(encoding="utf-8"))
    ref = frequency_tables.THESIS_FREQUENCIES_HZ
    assert data.keys() == ref.keys()
    for key, entry in ref.items():
        if isinstance(entry, dict) and not ({"present"} <= entry.keys()):
            assert data[key].keys() == entry.keys()
            for sub, value in entry.items():
                if sub == "note":
                    continue
                n_listed = 1 if isinstance(value, float) else max(len(v) for v in value.values()) \
                    if isinstance(value, dict) else len(value)
                assert len(data[key][sub]) == n_listed + 3
                assert data[key][sub] == sorted(data[key][sub])
        else:
            assert len(data[key]) == 3 + 3
    assert result.max_relative("present") < 5e-4
    assert result.max_relative("ansys") < 3e-3
    assert result.max_relative("shifrin_ruotolo_1999") < 1e-3


def test_frequency_tables_command_line_with_plots(tmp_path, capsys):
    out = tmp_path / "plots"
    assert frequency_tables.main(["--json", str(tmp_path / "f.json"), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "table_3_4_cracked_cantilever" in text and "largest |difference|" in text
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert "cracked_cantilever.png" in pngs and "section_5_1_cracked_frame_3_bay.png" in pngs
    assert len(pngs) == 17  # one per structure (the L1 = 1 m frame serves two tables)


def test_modes_of_a_scenario_file_are_those_of_its_structure(tmp_path, capsys):
    # The README's first example command: `vsi modes my_frame.toml --numbering` on a scenario file.
    from scenarios.data import EXAMPLES_DIR
    from scenarios.files.scenario_file import load_scenario
    from scenarios.modal_analysis import analyse

    example = EXAMPLES_DIR / "my_frame.toml"
    out_json = tmp_path / "my_frame.json"
    assert main(["modes", str(example), "--no-plots", "--json", str(out_json)]) == 0
    text = capsys.readouterr().out
    assert "my_frame: from" in text and "crack: member 1 at 12.5 m" in text
    data = json.loads(out_json.read_text(encoding="utf-8"))
    expected = analyse(load_scenario(example).structure, 8).modes.frequencies_hz
    assert [m["frequency_hz"] for m in data["modes"]] == pytest.approx(list(expected), rel=1e-12)


def test_the_dominant_kind_says_its_rule_and_names_mixed_modes(capsys):
    # Mode 3 of the thesis's cracked 2-storey frame (§5.2): deck 0.44 of its kinetic energy, sway 0.463,
    # vertical off the deck 0.097: the largest is sway, the deck within 0.9 of it, so "sway/deck".
    assert main(["modes", "--name", "section_5_2_cracked_storey_frame_2_storey", "--no-plots"]) == 0
    text = capsys.readouterr().out
    row = next(line for line in text.splitlines() if line.strip().startswith("3 "))
    assert row.split()[-1] == "sway/deck"
    assert "dominant: the largest of three shares of the mode's kinetic energy" in " ".join(text.split())
