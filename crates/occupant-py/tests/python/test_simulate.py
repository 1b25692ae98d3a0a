"""The package against the command line: simulate (history and summary peaks bit for
bit), overrides, dicts, eval, derive; errors; the GIL released during a run."""

import threading
import time

import numpy as np
import pytest

import occupant
from conftest import SCENARIOS, cli, history, summary

FRONTAL = SCENARIOS / "frontal_15mph.toml"
SIDE = SCENARIOS / "seed/10_4_side_muscles.toml"


def bits(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def assert_same_run(sim: occupant.Simulation, out) -> None:
    header, columns = history(out / "history.csv")
    assert [f"{n} [{u}]" for n, u in sim.units.items()] == header
    for (name, values), expected in zip(sim.columns.items(), columns):
        assert values.dtype == np.float64
        np.testing.assert_array_equal(bits(values), bits(expected), err_msg=name)
    s = summary(out / "summary.json")
    assert sim.summary["status"] == s["status"] == "completed"
    assert sim.summary["peaks"].keys() == s["peaks"].keys()
    for col, peak in s["peaks"].items():
        got = sim.summary["peaks"][col]
        assert (bits(got["value"]), bits(got["time"])) == (bits(peak["value"]), bits(peak["time"])), col
    assert sim.summary["injury"] == s["injury"]
    assert sim.summary["events"] == s["events"]


def test_simulate_equals_the_command_line_bit_for_bit(occupant_bin, tmp_path):
    for path in (FRONTAL, SIDE):
        out = tmp_path / path.stem
        cli(occupant_bin, "simulate", path, "--out", out)
        sim = occupant.Scenario.from_file(path).simulate()
        assert_same_run(sim, out)
    df = sim.to_pandas()
    assert df.attrs["units"]["t"] == "s"
    np.testing.assert_array_equal(bits(df["theta_h"]), bits(sim["theta_h"]))
    table = sim.to_arrow()
    assert table.schema.field("theta_h").metadata[b"unit"] == sim.units["theta_h"].encode()


def test_overrides_equal_a_file_with_the_same_values(occupant_bin, tmp_path):
    """A scenario key and an occupant key overridden from Python equal the variant
    written as files (the sweep's case files) and run by `occupant simulate`."""
    sc = occupant.Scenario.from_file(SIDE).with_overrides(
        {"laws.muscle_levels.nt": "8 ft*lbf", "occupant.joints.nt.stop.k1": "x 0.5"}
    )
    assert sc.occupant is not None and "extends" in sc.occupant
    (tmp_path / "scenario.toml").write_text(sc.text)
    (tmp_path / "occupant.toml").write_text(sc.occupant)
    cli(occupant_bin, "simulate", tmp_path / "scenario.toml", "--out", tmp_path / "out")
    assert_same_run(sc.simulate(), tmp_path / "out")
    # Overrides accumulate on the original text.
    again = sc.with_overrides({"t_end": "20 ms"})
    assert "8 ft*lbf" in again.text and again.occupant == sc.occupant


def test_a_dict_is_a_scenario():
    d = {
        "occupant": "chapter8",
        "t_end": "5 ms",
        "output_interval": "1 ms",
        "gravity": "0 m/s^2",
        "laws": {"stops": True, "elastic": False, "neck_spring": True, "muscles": False},
        "initial": {"velocity": {"x_1": "15 mph"}},
    }
    sim = occupant.Scenario.from_dict(d).simulate()
    assert sim.status == "completed"
    np.testing.assert_allclose(sim["t"], [0.0, 0.001, 0.002, 0.003, 0.004, 0.005])


def test_bad_input_raises_naming_the_key():
    with pytest.raises(occupant.OccupantError, match="t_end"):
        occupant.Scenario.from_dict({"occupant": "chapter8", "t_end": "5 furlongs"})
    with pytest.raises(occupant.OccupantError, match="no_such.toml"):
        occupant.Scenario.from_file("no_such.toml")
    with pytest.raises(occupant.OccupantError, match="occupant"):
        occupant.Scenario.from_dict({"occupant": "nobody", "t_end": "5 ms"})
    with pytest.raises(occupant.OccupantError, match="q"):
        occupant.evaluate(3, [0.0], [0.0])
    with pytest.raises(occupant.OccupantError, match="--weight"):
        occupant.derive("body", weight="heavy")


def test_eval_equals_the_command_line(occupant_bin, tmp_path):
    nq = 3 * 3 + 9
    rng = np.random.default_rng(7)
    q, qdot = (rng.uniform(-0.3, 0.3, nq) for _ in range(2))
    q[-3:] = [0.0, 0.0, -0.1]
    import json

    state = tmp_path / "state.json"
    state.write_text(json.dumps({"q": list(q), "qdot": list(qdot)}))
    want = json.loads(cli(occupant_bin, "eval", "--torso", "3", "--state", state, "--forces", "all", "--measures"))
    got = occupant.evaluate(3, q, qdot, forces="all", measures=True)
    np.testing.assert_array_equal(bits(got["G"]), bits(np.array(want["G"])))
    np.testing.assert_array_equal(bits(got["f"]), bits(np.array(want["f"])))
    assert got["measures"] == want["measures"]


def test_derive_equals_the_command_line(occupant_bin):
    import json

    want = json.loads(cli(occupant_bin, "derive", "body", "--weight", "100 lbf", "--json"))
    assert occupant.derive("body", weight="100 lbf") == want
    text = cli(occupant_bin, "derive", "torso-stops", "--front", "105 deg")
    assert occupant.derive("torso-stops", front="105 deg", json_output=False) + "\n" in (text, text + "\n")


def test_the_gil_is_released_during_a_run():
    """While a run goes on in another thread, this thread keeps running Python."""
    sc = occupant.Scenario.from_file(SIDE)
    done = threading.Event()
    ticks = 0

    def run():
        sc.simulate()
        done.set()

    t = threading.Thread(target=run)
    started = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0)
    t.join()
    wall = time.perf_counter() - started
    assert wall > 0.05, "the run was too short to tell"
    assert ticks > 100, f"{ticks} ticks in {wall:.2f} s: the run held the GIL"
