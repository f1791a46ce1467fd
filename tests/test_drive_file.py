"""Invalid drive files are rejected with a message naming the field and the reason; the CLI
exits with status 2 and prints no traceback."""

from __future__ import annotations

import copy
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from beltdrive.cli import main
from beltdrive.geometry import GeometryError
from beltdrive.model import DriveFileError, load_drive, parse_drive
from beltdrive.oracle.system import compile_drive

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
CONSOLE_SCRIPT = Path(sys.executable).parent / "beltdrive"

BASE = tomllib.loads((EXAMPLES / "cepon2009_steady.toml").read_text())


def _idler(name, centre, radius=0.04):
    return {"name": name, "center_m": list(centre), "radius_m": radius, "inertia_kg_m2": 1e-3}


def _missing(d):
    del d["belt"]["density_kg_m3"]


def _negative_radius(d):
    d["pulleys"][0]["radius_m"] = -0.05


def _unknown_key(d):
    d["belt"]["colour"] = "black"


def _overlap(d):
    d["pulleys"][1]["center_m"] = [0.15, 0.0]  # 0.15 m < 2 * 0.08125 m


def _step(d):
    d["solver"]["step_s"] = 2.0  # t_end_s = 1.5


def _clockwise(d):
    d["pulleys"].append(_idler("idler", (0.12, 0.3)))
    d["belt"]["route"] = ["driver", "idler", "driven"]  # clockwise around the triangle


def _inside(d):
    # 'idler' lies inside the triangle driver-driven-top: the belt cannot wrap it on its inner side
    d["pulleys"].append(_idler("top", (0.12, 0.6)))
    d["pulleys"].append(_idler("idler", (0.12, 0.2)))


def _infinite_modulus(d):
    d["belt"]["youngs_modulus_Pa"] = float("inf")


def _nan_centre(d):
    d["pulleys"][1]["center_m"] = [float("nan"), 0.0]


def _no_contact_points(d):
    d["contact"]["points"] = []  # the belt would fall through the pulleys


def _number_as_string(d):
    d["pulleys"][0]["friction"] = "0.8"  # strict types: not converted to 0.8


def _boolean_as_number(d):
    d["pulleys"][0]["friction"] = True  # not taken as 1.0


def _duplicate_names(d):
    d["pulleys"][1]["name"] = d["pulleys"][0]["name"]


def _integer_as_string(d):
    d["belt"]["elements"] = "40"


# (case, where it is detected, words the message must contain: the field and the reason)
CASES = [
    (_missing, "load", ["belt.density_kg_m3", "missing"]),
    (_negative_radius, "load", ["pulleys.0.radius_m", "greater than 0"]),
    (_unknown_key, "load", ["belt.colour", "unknown key"]),
    (_overlap, "load", ["pulleys", "'driver'", "'driven'", "overlap"]),
    (_step, "load", ["solver", "step_s", "t_end_s", "larger"]),
    (_clockwise, "compile", ["route", "clockwise", "counterclockwise"]),
    (_inside, "compile", ["'idler'", "inner side", "inside"]),
    (_infinite_modulus, "load", ["belt.youngs_modulus_Pa", "finite number"]),
    (_nan_centre, "load", ["pulleys.1.center_m.0", "finite number"]),
    (_no_contact_points, "load", ["contact.points", "at least 1 item"]),
    (_number_as_string, "load", ["pulleys.0.friction", "valid number"]),
    (_boolean_as_number, "load", ["pulleys.0.friction", "valid number"]),
    (_integer_as_string, "load", ["belt.elements", "valid integer"]),
    (_duplicate_names, "load", ["pulleys: the names must be unique", "'driver'"]),
]
IDS = ["missing-field", "negative-radius", "unknown-key", "overlapping-pulleys", "step-larger-than-end",
       "clockwise-route", "pulley-inside-hull", "infinite-modulus", "nan-centre", "no-contact-points",
       "number-as-string", "boolean-as-number", "integer-as-string", "duplicate-names"]


def _modified(case) -> dict:
    d = copy.deepcopy(BASE)
    case(d)
    return d


def _toml(d: dict) -> str:
    """Minimal TOML writer for the drive dictionaries used here."""
    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return '"' + v + '"'
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(val(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {val(x)}" for k, x in v.items()) + " }"
        return repr(float(v)) if isinstance(v, float) else str(v)

    lines = [f"{k} = {val(v)}" for k, v in d.items() if not isinstance(v, (dict, list)) or
             (isinstance(v, list) and not (v and isinstance(v[0], dict)))]
    for k, v in d.items():
        if isinstance(v, dict):
            lines.append(f"[{k}]")
            lines += [f"{kk} = {val(vv)}" for kk, vv in v.items()]
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for item in v:
                lines.append(f"[[{k}]]")
                lines += [f"{kk} = {val(vv)}" for kk, vv in item.items()]
    return "\n".join(lines) + "\n"


def test_the_examples_are_valid():
    for path in EXAMPLES.glob("*.toml"):
        load_drive(path)
    # the TOML writer of this module round-trips the base drive
    assert tomllib.loads(_toml(BASE)) == BASE


@pytest.mark.parametrize("case, stage, words", CASES, ids=IDS)
def test_invalid_drive_is_rejected_with_field_and_reason(case, stage, words):
    data = _modified(case)
    if stage == "load":
        with pytest.raises(DriveFileError) as err:
            parse_drive(data)
    else:
        drive = parse_drive(data)  # valid as a file, but the belt cannot be laid
        with pytest.raises(GeometryError) as err:
            compile_drive(drive, contact=False)
    msg = str(err.value)
    for w in words:
        assert w in msg, (w, msg)


@pytest.mark.parametrize("case, stage, words", CASES, ids=IDS)
def test_cli_rejects_invalid_drive_with_status_2(case, stage, words, tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(_toml(_modified(case)))
    rc = main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"])
    cap = capsys.readouterr()
    assert rc == 2
    assert "Traceback" not in cap.err + cap.out
    assert "error" in cap.err and str(path) in cap.err
    for w in words:
        assert w in cap.err, (w, cap.err)
    assert not (tmp_path / "out").exists()  # nothing was run


def test_cli_rejects_unreadable_files(tmp_path, capsys):
    assert main(["run", str(tmp_path / "absent.toml"), "--no-progress"]) == 2
    bad = tmp_path / "broken.toml"
    bad.write_text("[belt\nelements = 3\n")
    assert main(["run", str(bad), "--no-progress"]) == 2
    cap = capsys.readouterr()
    assert "cannot read file" in cap.err and "not valid TOML" in cap.err
    assert "Traceback" not in cap.err


def test_console_script_exit_status_and_message(tmp_path):
    assert CONSOLE_SCRIPT.exists(), CONSOLE_SCRIPT
    path = tmp_path / "bad.toml"
    path.write_text(_toml(_modified(_negative_radius)))
    proc = subprocess.run([str(CONSOLE_SCRIPT), "run", str(path), "--out", str(tmp_path / "o"), "--no-progress"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "pulleys.0.radius_m" in proc.stderr and "greater than 0" in proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout


def test_model_step_pins_the_step_scaled_contact_parameters():
    """contact.model_step_s: the default tangential tolerance and the relaxation time follow it,
    not the integration step (so a larger step keeps the contact model)."""
    import tomllib
    from pathlib import Path

    from beltdrive.model import parse_drive
    from beltdrive.oracle.system import compile_drive

    base = tomllib.loads(Path("examples/cepon2009_steady.toml").read_text())
    base["contact"].pop("model_step_s", None)
    models = {}
    for step, model_step in ((4e-6, None), (5e-6, None), (5e-6, 4e-6)):
        data = {**base, "solver": {**base["solver"], "step_s": step},
                "contact": {**base["contact"], **({"model_step_s": model_step} if model_step else {})}}
        c = compile_drive(parse_drive(data, name="x")).contact
        models[(step, model_step)] = (c.tol_T, c.tol_N, c.inv_tau)
    a, b, c = models[(4e-6, None)], models[(5e-6, None)], models[(5e-6, 4e-6)]
    assert c == a
    assert b[0] == pytest.approx(a[0] * 1.25, rel=1e-12) and b[2] == pytest.approx(a[2] / 1.25, rel=1e-12)
    assert b[1] == a[1]  # the normal tolerance does not depend on the step
    with pytest.raises(Exception, match="model_step_s"):
        parse_drive({**base, "contact": {**base["contact"], "model_step_s": -1.0}}, name="x")
