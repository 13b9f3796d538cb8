"""pathtrack.check: the [expect] bounds, as `pathtrack check --json`."""

import json

import pathtrack
from conftest import PAPER, REPO


def test_check_is_the_cli(cli):
    outcomes = pathtrack.check([PAPER])
    assert outcomes and all(o.passed for o in outcomes)
    cli_out = json.loads(cli("check", "--json", PAPER).stdout)
    assert [o.to_dict() for o in outcomes] == [
        {
            "scenario": c["scenario"],
            "controller": c["controller"],
            "metric": c["metric"],
            "measured": c["value"],
            "bound": c["bound"],
            "passed": c["pass"],
        }
        for c in cli_out
    ]


def test_a_violated_bound(tmp_path):
    text = PAPER.read_text().replace('"../models/', f'"{REPO}/models/')
    old = "max_normal_error_m = 0.5e-3                  # measured 0.459 mm"
    assert old in text
    p = tmp_path / "tight.toml"
    p.write_text(text.replace(old, "max_normal_error_m = 0.1e-3"))
    outcomes = pathtrack.check(str(p))
    failed = [o for o in outcomes if not o.passed]
    assert [(o.controller, o.metric) for o in failed] == [("arai-tachi", "max_normal_error_m")]
    assert failed[0].bound == "≤ 0.0001"
    assert float(failed[0].measured) > 1e-4 or "mm" in failed[0].measured
