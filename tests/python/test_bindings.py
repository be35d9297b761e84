"""The Python bindings (import drillsim) against the CLI they wrap: the same
numbers bit for bit, the same refusals with the same messages, the
physics in the units the stubs promise, and side by side with the
interface package rosidl generates (import drillstring_sim)."""

import ast
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import drillsim

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "target" / "release" / "drillstring_sim"
DEFAULT = str(ROOT / "params" / "default.yaml")


def read_csv(path):
    """The CLI's CSV: its header and rows as floats (written in shortest
    round-trip digits, so each parses back to the same bits)."""
    lines = Path(path).read_text().splitlines()
    header = lines[0].split(",")
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    return header, rows


def columns(header, rows, prefix):
    """The columns named prefix_0, prefix_1, ... as an (n, k) array."""
    idx = []
    k = 0
    while f"{prefix}_{k}" in header:
        idx.append(header.index(f"{prefix}_{k}"))
        k += 1
    return rows[:, idx]


def test_a_run_equals_simulate_bit_for_bit(tmp_path):
    sets = ["top.surface_torque=5000.0", "bit.cg_offset=0.01"]
    out = tmp_path / "run.csv"
    cmd = [str(CLI), "simulate", "--params", DEFAULT, "--duration", "0.3", "--output", str(out)]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, capture_output=True, timeout=300)
    header, rows = read_csv(out)

    sim = drillsim.Simulator(DEFAULT, sets)
    first = sim.sample()
    got = sim.run(0.3)
    assert sim.steps == round(0.3 / sim.time_step) == len(rows) - 1
    for name in ["x", "y", "z", "phi", "omega"]:
        want = columns(header, rows, name)
        assert np.array_equal(first[name][0], want[0]), name
        assert np.array_equal(got[name], want[1:]), name
    assert np.array_equal(got["time"], rows[1:, header.index("time")])
    for name in ["wob", "tob", "rop", "surface_torque", "hook_load"]:
        assert np.array_equal(got[name], rows[1:, header.index(name)]), name
    assert np.array_equal(got["axial_force"], columns(header, rows, "axial_force")[1:])
    assert np.array_equal(got["torque"], columns(header, rows, "torque")[1:])
    fx = rows[1:, [header.index(f"stab_{k}_fx") for k in range(3)]]
    assert np.array_equal(got["stabilizer_fx"], fx)
    # The shapes the stubs promise.
    n, bodies = len(rows) - 1, len(sim.body_depths)
    assert got["omega"].shape == (n, bodies) and got["torque"].shape == (n, bodies - 1)
    assert got["stabilizer_fy"].shape == (n, len(sim.stabilizer_depths)) == (n, 3)


def test_every_keeps_the_steps_simulate_rate_keeps_and_runs_repeat_bit_for_bit():
    a = drillsim.Simulator(DEFAULT, ["top.surface_torque=5000.0"])
    every = a.run(0.1, every=10)
    b = drillsim.Simulator(DEFAULT, ["top.surface_torque=5000.0"])
    full = b.run(0.1)
    assert np.array_equal(every["omega"], full["omega"][9::10])
    b.reset()
    assert b.steps == 0 and b.time == 0.0
    again = b.run(0.1)
    assert np.array_equal(again["omega"], full["omega"])


def test_5000_nm_spins_the_collar_up_at_69_27_rad_per_s2():
    # Thesis 4.2.1: 5000 N m on the collar's 72.18 kg m^2 (the same figure
    # test_node checks over DDS to 0.05 %); here the torque is latched
    # through set_inputs on the spin-up scenario with its torque at 0.
    spin_up = str(ROOT / "params" / "thesis_spin_up.yaml")
    sim = drillsim.Simulator(spin_up, ["top.surface_torque=0.0"])
    sim.set_inputs(surface_torque=5000.0)
    out = sim.run(2.0, every=10)
    late = (out["time"] >= 0.5) & (out["time"] <= 2.0)
    slope = np.polyfit(out["time"][late], out["omega"][late, -1], 1)[0]
    assert abs(slope / 69.27 - 1) < 5e-4, slope


def test_bad_params_raise_the_message_the_cli_prints():
    bad = "string.segments=0"
    with pytest.raises(drillsim.ParamsError) as e:
        drillsim.Simulator(DEFAULT, [bad])
    p = subprocess.run([str(CLI), "simulate", "--params", DEFAULT, "--set", bad, "--duration", "0.1",
                        "--output", "/dev/null.csv"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2
    assert str(e.value) in p.stderr and "string.segments" in str(e.value), (str(e.value), p.stderr)
    with pytest.raises(drillsim.ParamsError, match="none.yaml"):
        drillsim.Simulator(str(ROOT / "params" / "none.yaml"))
    # A gain past the drive's loop: refused on its key, as the node does.
    with pytest.raises(drillsim.ParamsError, match="top_drive.stiff_p"):
        drillsim.Simulator(DEFAULT, ["top_drive.enabled=true", "top_drive.stiff_p=1e9"])


def test_bad_inputs_raise_naming_the_field_and_latch_nothing_of_the_call():
    sim = drillsim.Simulator(DEFAULT)
    sim.set_inputs(surface_torque=1000.0)
    with pytest.raises(drillsim.InputError, match=r"surface_torque.torque = 1e9|surface_torque.torque = 1000000000.0"):
        sim.set_inputs(surface_torque=1e9)
    with pytest.raises(drillsim.InputError, match="hook_load.load"):
        sim.set_inputs(surface_torque=3000.0, hook_load=-1.0)
    with pytest.raises(drillsim.InputError, match="speed_setpoint.speed"):
        sim.set_inputs(speed_setpoint=1.0)  # no top drive in this run
    out = sim.run(0.01)
    assert np.all(out["surface_torque"] == 1000.0)
    with pytest.raises(ValueError, match="duration"):
        sim.run(float("nan"))


def test_modes_equal_the_clis(tmp_path):
    out = tmp_path / "modes.json"
    subprocess.run([str(CLI), "modes", "--params", DEFAULT, "--count", "8", "--output", str(out)],
                   check=True, capture_output=True, timeout=300)
    want = json.loads(out.read_text())
    got = drillsim.modes(DEFAULT, count=8)
    assert len(got) == len(want) == 8
    for g, w in zip(got, want):
        assert g["frequency_hz"] == w["frequency_hz"] and g["rigid"] == w["rigid"]
        assert np.array_equal(g["shape"], np.array(w["shape"]))
        assert g["direction"] in ("axial", "torsional", "lateral")


def test_the_interface_package_and_the_bindings_import_side_by_side():
    from drillstring_sim.msg import BitState  # rosidl's package
    from drillstring_sim.srv import StepSimulation
    assert BitState and StepSimulation and drillsim.Simulator


def test_the_stubs_cover_what_the_module_exports():
    stub = ast.parse((Path(drillsim.__file__).parent / "_core.pyi").read_text())
    names = {n.name for n in stub.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    assert set(drillsim.__all__) <= names
    methods = {n.name for c in stub.body if isinstance(c, ast.ClassDef) and c.name == "Simulator"
               for n in c.body if isinstance(n, ast.FunctionDef)}
    public = {m for m in dir(drillsim.Simulator) if not m.startswith("_")}
    assert public <= methods, public - methods
    assert drillsim.Simulator.run.__doc__ and drillsim.modes.__doc__


def test_streams_carry_the_nodes_rig_topics_on_its_schedule_and_leave_the_physics_alone():
    with_streams = drillsim.Simulator(DEFAULT, streams=True)
    plain = drillsim.Simulator(DEFAULT)
    a, b = with_streams.run(1.0, every=10), plain.run(1.0, every=10)
    for k in b:
        assert np.array_equal(a[k], b[k]), k
    s = with_streams.streams()
    # The KPIs come with the state, at node.publish_rate (100 Hz), and each
    # surface sensor at its rate (100 Hz by default, no dropouts).
    kpis = s["drilling_kpis"]
    assert np.allclose(kpis["time"], np.arange(1, 101) * 0.01, rtol=0, atol=1e-12)
    assert {"stick_slip_index", "mse", "whirl_ratio", "bit_rpm_mean", "controller"} <= set(kpis)
    torque = s["sensors/torque"]
    assert len(torque["time"]) == 100
    # Its true value is the surface torque the params file applies (3000 N m);
    # the reading is the same through a lag, with 50 N m of noise.
    assert np.all(torque["true_value"] == 3000.0)
    assert abs(np.mean(torque["value"][50:]) - 3000.0) < 50.0
    assert len(s["downhole/high_rate"]["time"]) == 500  # 500 Hz
    assert {"sensors/speed", "sensors/hook_load", "sensors/block_position"} <= set(s)
    assert with_streams.streams() == {}  # taken
    with pytest.raises(ValueError, match="streams=True"):
        plain.streams()


def test_incidents_go_in_as_the_service_takes_them_and_show_in_the_streams():
    sim = drillsim.Simulator(DEFAULT, streams=True)
    sim.run(0.5)
    with pytest.raises(drillsim.InputError, match="inject_incident.kind"):
        sim.inject_incident("earthquake")
    sim.inject_incident("sensor_failure", sensor="torque", failure="frozen")
    sim.run(0.5)
    s = sim.streams()
    (kind,), (t0,), (scripted,) = s["incidents"]["kind"], s["incidents"]["time"], s["incidents"]["scripted"]
    assert (kind, scripted) == ("sensor_failure", False) and abs(t0 - 0.5) < 1e-9, (kind, t0, scripted)
    # A frozen sensor repeats its last reading from then on.
    torque = s["sensors/torque"]
    after = torque["value"][torque["time"] > 0.5 + 1e-9]
    assert len(after) == 50 and np.all(after == after[0])


def test_drawworks_commands_move_the_block_as_the_topic_does():
    with pytest.raises(drillsim.InputError, match="drawworks_command.mode"):
        drillsim.Simulator(DEFAULT).set_inputs(block_velocity=0.05)  # no drawworks here
    sim = drillsim.Simulator(str(ROOT / "params" / "drilling.yaml"), ["drawworks.enabled=true"], streams=True)
    with pytest.raises(drillsim.InputError, match="drawworks_command.block_velocity"):
        sim.set_inputs(block_velocity=100.0)  # beyond the rated 1.5 m/s
    sim.set_inputs(drawworks_mode="velocity", block_velocity=0.05)
    sim.run(2.0)
    block = sim.streams()["sensors/block_position"]
    late = block["time"] >= 1.0
    # Off bottom after the first ~0.1 m, the string hangs at a steady
    # tension, so its top follows the drum (the line's axial mode is
    # overdamped: zeta ~ 3), at the commanded 0.05 m/s.
    slope = np.polyfit(block["time"][late], block["true_value"][late], 1)[0]
    assert abs(slope / 0.05 - 1) < 0.02, slope
