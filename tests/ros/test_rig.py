"""The rig around the string over DDS: the top drive's speed_setpoint
topic (setpoint, run-time controller switch, bad setpoints refused with
the field named) and the drilling_kpis topic (its stick-slip index is its
definition applied to the bit_state samples; on the stick-slip scenario it
reads full stick-slip under the stiff drive and steady rotation after a
switch to impedance matching)."""

import math
import subprocess
import sys

import numpy as np
import pytest

from diagnostic_msgs.msg import DiagnosticArray
from drillstring_sim.msg import (BitState, DownholeSample, DrillingKpis, SensorReading, SpeedSetpoint,
                                 SurfaceState)
from drillstring_sim.srv import StepSimulation
from rcl_interfaces.msg import Log
from std_srvs.srv import Trigger

from conftest import ROOT
from test_node import diag_value, publisher, t

SETPOINT = 2 * math.pi  # 60 rpm


def step(ros, n, steps):
    r = ros.call(StepSimulation, n.topic("step"), StepSimulation.Request(steps=steps), timeout=120.0)
    assert r.success, r.message
    return r.sim_time


def since_reset(readings):
    """The messages after the stamps last went back (a reset restarts sim
    time at 0), or none if they never did."""
    stamps = [t(m.header.stamp) for m in readings]
    back = [i for i in range(1, len(stamps)) if stamps[i] < stamps[i - 1]]
    return readings[back[-1]:] if back else []


def test_the_speed_setpoint_drives_the_top_drive_and_bad_setpoints_are_refused(ros, start_node):
    n = start_node(overrides=["node.start_paused:=true", "top_drive.enabled:=true"])
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    logs = ros.collect(Log, "/rosout")
    surface = ros.collect(SurfaceState, n.topic("surface_state"), matched=True)
    kpis = ros.collect(DrillingKpis, n.topic("drilling_kpis"), matched=True)
    pub = publisher(ros, SpeedSetpoint, n.topic("speed_setpoint"))
    # Past the rated speed, NaN, an unknown controller, a ramp past the
    # rated 2 rad/s^2, and soft_speed, whose design gains on this 60 m
    # collar (I = J w_s^2 at its 84 rad/s mode) the drive cannot hold.
    for bad in [SpeedSetpoint(speed=1.0e3), SpeedSetpoint(speed=float("nan")),
                SpeedSetpoint(speed=1.0, controller="pid"), SpeedSetpoint(speed=1.0, acceleration=3.0),
                SpeedSetpoint(speed=1.0, controller="soft_speed")]:
        pub.publish(bad)
    ros.spin_until(lambda: diag_value(diags, "rejected_speed_setpoint") == "5", 20.0, "5 rejections counted")
    ros.spin_until(lambda: sum(1 for m in logs if m.level == 30) >= 5, 20.0, "5 rosout warnings")
    text = "\n".join(m.msg for m in logs if m.level == 30)
    for needle in ["speed_setpoint.speed = 1000.0", "[-25.0, 25.0] rad/s", "speed_setpoint.speed = NaN",
                   'speed_setpoint.controller = "pid"', "stiff_pi, soft_speed, z_torque",
                   "speed_setpoint.acceleration = 3.0", "[0.0, 2.0] rad/s^2",
                   'speed_setpoint.controller = "soft_speed"', "make it unstable"]:
        assert needle in text, (needle, text)
    # A good setpoint with a ramp of its own (1 rad/s^2, half the rated),
    # then held by the stiff loop against the mud's drag
    # (c L w = 240 N m s/rad x w).
    pub.publish(SpeedSetpoint(speed=5.0, acceleration=1.0))
    ros.spin_until(lambda: diag_value(diags, "accepted_inputs") == "1", 20.0, "the setpoint taken")
    step(ros, n, 8000)
    ros.spin_until(lambda: surface and t(surface[-1].header.stamp) >= 8.0 - 1e-9, 20.0, "8 s of surface state")
    # On the ramp the quill follows 1 rad/s^2 (the stiff loop tracks a ramp
    # with a small lag; the rated ramp would be at 2 t, 2 rad/s away).
    ramp = [m for m in surface if 2.0 <= t(m.header.stamp) <= 4.0]
    assert ramp and all(abs(m.rotation_speed - t(m.header.stamp)) < 0.1 for m in ramp), \
        [(t(m.header.stamp), m.rotation_speed) for m in ramp[:5]]
    late = [m for m in surface if t(m.header.stamp) >= 6.0]
    assert all(abs(m.rotation_speed / 5.0 - 1) < 0.01 for m in late), [m.rotation_speed for m in late[:5]]
    assert abs(late[-1].applied_torque / (240.0 * 5.0) - 1) < 0.02, late[-1].applied_torque
    ros.spin_until(lambda: kpis and t(kpis[-1].header.stamp) >= 8.0 - 1e-9, 20.0, "the KPIs")
    assert kpis[-1].controller == "stiff_pi" and kpis[-1].speed_setpoint == 5.0
    # Switched at run time by the same topic, and recorded as such.
    pub.publish(SpeedSetpoint(speed=5.0, controller="z_torque"))
    ros.spin_until(lambda: diag_value(diags, "accepted_inputs") == "2", 20.0, "the switch taken")
    step(ros, n, 10)
    ros.spin_until(lambda: kpis[-1].controller == "z_torque", 20.0, "the KPIs naming z_torque")


def test_without_a_top_drive_a_setpoint_is_refused_saying_so(ros, start_node):
    n = start_node()
    logs = ros.collect(Log, "/rosout")
    pub = publisher(ros, SpeedSetpoint, n.topic("speed_setpoint"))
    pub.publish(SpeedSetpoint(speed=1.0))
    ros.spin_until(lambda: any("top_drive.enabled = false" in m.msg for m in logs), 20.0, "the refusal")
    kpis = ros.collect(DrillingKpis, n.topic("drilling_kpis"))
    ros.spin_until(lambda: kpis, 20.0, "the KPIs")
    assert kpis[-1].controller == "none"


def test_the_stick_slip_index_reads_stick_slip_and_its_cure(ros, start_node):
    n = start_node("params/stick_slip.yaml", ["node.start_paused:=true", "node.publish_rate:=20.0"])
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    bits = ros.collect(BitState, n.topic("bit_state"), matched=True)
    kpis = ros.collect(DrillingKpis, n.topic("drilling_kpis"), matched=True)
    assert step(ros, n, 40000) == 40.0
    ros.spin_until(lambda: kpis and t(kpis[-1].header.stamp) >= 40.0 - 1e-9, 60.0, "40 s of KPIs")
    k = kpis[-1]
    # The definition on the bit's own published samples of the window
    # (20 s, the default node.kpi_window): the same numbers.
    rpm = np.array([b.rpm for b in bits if 20.0 - 1e-9 <= t(b.header.stamp) <= 40.0 + 1e-9])
    assert len(rpm) == 401, len(rpm)
    assert abs(k.window - 20.0) < 1e-9
    assert math.isclose(k.stick_slip_index, (rpm.max() - rpm.min()) / (2 * rpm.mean()), rel_tol=1e-9)
    assert math.isclose(k.bit_rpm_mean, rpm.mean(), rel_tol=1e-9)
    # Full stick-slip under the stiff drive; /diagnostics says so too.
    assert k.stick_slip_index > 1.0 and k.controller == "stiff_pi", k
    ros.spin_until(lambda: diag_value(diags, "sim_time") == "40.000000", 20.0, "diagnostics at 40 s")
    assert float(diag_value(diags, "stick_slip_index")) == pytest.approx(k.stick_slip_index, abs=1e-4)
    assert diag_value(diags, "top_drive_controller") == "stiff_pi"
    # Impedance matching switched on at run time: steady within 20 s.
    pub = publisher(ros, SpeedSetpoint, n.topic("speed_setpoint"))
    pub.publish(SpeedSetpoint(speed=SETPOINT, controller="z_torque"))
    ros.spin_until(lambda: diag_value(diags, "accepted_inputs") == "1", 20.0, "the switch taken")
    step(ros, n, 40000)
    ros.spin_until(lambda: t(kpis[-1].header.stamp) >= 80.0, 60.0, "80 s of KPIs")
    assert kpis[-1].controller == "z_torque", kpis[-1]
    assert kpis[-1].stick_slip_index < 0.3, kpis[-1]
    assert abs(kpis[-1].bit_rpm_mean / 60.0 - 1) < 0.02, kpis[-1]


def test_the_example_impedance_damper_stops_the_stick_slip(ros, start_node):
    """examples/impedance_damper.py, run as a user would (its own process),
    against the stick-slip scenario paced at 4x real time: the node's own
    KPI reads full stick-slip under the stiff drive, then steady rotation
    once the damper writes the setpoints."""
    n = start_node("params/stick_slip.yaml", ["node.real_time_factor:=4.0", "top_drive.max_acceleration:=20.0"])
    kpis = ros.collect(DrillingKpis, n.topic("drilling_kpis"), matched=True)
    ros.spin_until(lambda: kpis and t(kpis[-1].header.stamp) >= 40.0, 60.0, "40 s of stick-slip")
    assert kpis[-1].stick_slip_index > 1.0, kpis[-1]
    start = t(kpis[-1].header.stamp)
    damper = subprocess.Popen([sys.executable, str(ROOT / "examples/impedance_damper.py"),
                               "--namespace", n.namespace, "--duration", "120"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        ros.spin_until(lambda: kpis[-1].controller == "stiff_pi" and kpis[-1].speed_setpoint != SETPOINT,
                       30.0, "the damper's first setpoint")
        # Seen: 0.21 30 s after the start, 0.02 after 40 s, 0.001 after 50 s.
        ros.spin_until(lambda: t(kpis[-1].header.stamp) >= start + 50.0, 60.0, "50 s under the damper")
        assert damper.poll() is None, damper.stderr.read()
        assert kpis[-1].stick_slip_index < 0.3, kpis[-1]
        assert abs(kpis[-1].bit_rpm_mean / 60.0 - 1) < 0.05, kpis[-1]
    finally:
        damper.terminate()
        damper.wait(timeout=10)


def test_the_surface_sensors_have_their_rates_lags_noise_and_dropouts(ros, start_node):
    """The top drive holds 5 rad/s, so the true speed, torque and hook load
    are steady: what a reading adds to its true value is its noise
    (quantised). Rates, resolution, noise and dropout come from the params
    given here."""
    n = start_node(overrides=["node.start_paused:=true", "top_drive.enabled:=true",
                              "top_drive.speed_setpoint:=5.0", "initial.angular_velocity:=5.0",
                              "sensors.speed.noise:=0.02", "sensors.speed.resolution:=0.001",
                              "sensors.torque.rate:=50.0", "sensors.hook_load.dropout:=0.5",
                              "sensors.seed:=42"])
    topics = {k: ros.collect(SensorReading, n.topic(f"sensors/{k}"), matched=True)
              for k in ["torque", "speed", "hook_load", "block_position"]}
    # rclpy having matched the node's writers (matched=True) does not mean
    # the node has matched rclpy's readers, and a reading written before
    # that is not sent to them (CI once lost the first 0.17 s). So: run 2 s,
    # wait for a reading on every topic (hook_load: 20 due, half lost) and
    # for the last speed and torque ones, then reset. The run measured
    # below starts at t = 0 with every writer matched; its readings are
    # those after the stamps went back (a reset restarts them, seeded).
    step(ros, n, 2000)
    ros.spin_until(lambda: all(topics.values()) and all(t(topics[c][-1].header.stamp) >= 2.0 - 1e-9
                                                        for c in ["speed", "torque"]),
                   20.0, "the readings of the first 2 s")
    assert ros.call(Trigger, n.topic("reset"), Trigger.Request()).success

    # In bursts of 0.5 s (50 speed readings, within the history depth of
    # 100), each waited for: a burst deeper than the history would
    # outrun a slow reliable reader, as with any KeepLast publisher.
    for k in range(60):
        step(ros, n, 500)
        done = 0.5 * (k + 1) - 1e-9
        ros.spin_until(lambda: all((r := since_reset(topics[c])) and t(r[-1].header.stamp) >= done
                                   for c in ["speed", "torque"]),
                       20.0, f"the readings to {done:.1f} s")
    live = topics["speed"]
    speed, torque, hook = (since_reset(topics[c]) for c in ["speed", "torque", "hook_load"])
    # Rates on the step grid: speed 100 Hz (default), torque 50 Hz (set).
    assert np.allclose(np.diff([t(m.header.stamp) for m in speed]), 0.01, atol=1e-9)
    assert np.allclose(np.diff([t(m.header.stamp) for m in torque]), 0.02, atol=1e-9)
    # Speed: noise of 0.02 rad/s on a steady true value, on a 0.001 grid.
    late = [m for m in speed if t(m.header.stamp) >= 5.0]
    err = np.array([m.value - m.true_value for m in late])
    assert all(abs(m.value / 0.001 - round(m.value / 0.001)) < 1e-6 for m in late)
    # 2500 samples: the sd's standard error is 1.4 %; quantisation adds
    # 0.001^2 / 12 to the variance (0.02 %).
    assert abs(err.std() / 0.02 - 1) < 0.05, err.std()
    assert abs(err.mean()) < 4 * 0.02 / math.sqrt(len(err)), err.mean()
    assert late[-1].variance == pytest.approx(0.02 ** 2)
    # Hook load at 10 Hz with half the samples lost: 301 due in 30 s.
    kept = len(hook)
    assert abs(kept - 150.5) < 4 * math.sqrt(301 * 0.25), kept
    # A reset starts the same readings again (seeded, bit for bit).
    first = [(m.header.stamp.sec, m.header.stamp.nanosec, m.value) for m in speed if t(m.header.stamp) <= 2.0]
    count = len(live)
    assert ros.call(Trigger, n.topic("reset"), Trigger.Request()).success
    for k in range(4):
        step(ros, n, 500)
        done = 0.5 * (k + 1) - 1e-9
        ros.spin_until(lambda: len(live) > count and t(live[-1].header.stamp) >= done, 20.0,
                       f"the readings to {done:.1f} s after the reset")
    again = {(m.header.stamp.sec, m.header.stamp.nanosec): m.value for m in live[count:]}
    # Every reading of the measured run's first 2 s (0.01 s to 2 s, and the
    # one at 0 s if a reset publishes it) comes again.
    assert len(first) >= 200 and all(again.get((s, ns)) == v for s, ns, v in first), first[:3]


def test_the_downhole_sub_and_its_telemetry(ros, start_node):
    """Telemetry carries one sample per interval, each published a latency
    after it was taken (stamped when taken), equal to the high-rate
    sample of that instant; at rest in a vertical hole the accelerometer
    reads +g along the string."""
    n = start_node(overrides=["node.start_paused:=true", "downhole.rate:=100.0",
                              "downhole.telemetry_interval:=1.0", "downhole.telemetry_latency:=0.5",
                              "top.surface_torque:=0.0"])
    all_high = ros.collect(DownholeSample, n.topic("downhole/high_rate"), matched=True)
    all_tele = ros.collect(DownholeSample, n.topic("downhole/telemetry"), matched=True)
    # Until a first sample has come, the node may not have matched these
    # readers (rclpy's match says nothing of the node's): run 2 s (two
    # telemetry samples) and reset, then measure from t = 0.
    step(ros, n, 2000)
    ros.spin_until(lambda: all_high and t(all_high[-1].header.stamp) >= 2.0 - 1e-9 and len(all_tele) >= 2,
                   20.0, "the samples of the first 2 s")
    assert ros.call(Trigger, n.topic("reset"), Trigger.Request()).success
    for k in range(6):
        step(ros, n, 500)
        done = 0.5 * (k + 1) - 1e-9
        ros.spin_until(lambda: (h := since_reset(all_high)) and t(h[-1].header.stamp) >= done, 20.0,
                       f"downhole samples to {done:.1f} s")
    high = since_reset(all_high)
    # Taken at 0, 1, 2 s (arrived at 0.5, 1.5, 2.5 s); the one of 3 s is
    # still on its way at 3 s.
    ros.spin_until(lambda: len(since_reset(all_tele)) >= 3, 20.0, "three telemetry samples")
    tele = since_reset(all_tele)
    assert [t(m.header.stamp) for m in tele] == [0.0, 1.0, 2.0]
    by_stamp = {t(m.header.stamp): m for m in high}
    for m in tele[1:]:
        assert m == by_stamp[t(m.header.stamp)]
    assert high[-1].depth == 55.0
    assert abs(high[-1].acceleration_z / 9.81 - 1) < 0.01, high[-1]


def test_the_drawworks_command_moves_the_block_and_bad_commands_are_refused(ros, start_node):
    from drillstring_sim.msg import DrawworksCommand, HookLoad
    n = start_node("params/drilling.yaml", ["node.start_paused:=true", "drawworks.enabled:=true"])
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    logs = ros.collect(Log, "/rosout")
    surface = ros.collect(SurfaceState, n.topic("surface_state"), matched=True)
    bits = ros.collect(BitState, n.topic("bit_state"), matched=True)
    pub = publisher(ros, DrawworksCommand, n.topic("drawworks_command"))
    for bad in [DrawworksCommand(block_velocity=2.0), DrawworksCommand(mode="brake"),
                DrawworksCommand(wob=1.0e9), DrawworksCommand(rop=float("nan"))]:
        pub.publish(bad)
    ros.spin_until(lambda: diag_value(diags, "rejected_drawworks_command") == "4", 20.0, "4 rejections")
    hook = publisher(ros, HookLoad, n.topic("hook_load"))
    hook.publish(HookLoad(load=1.0e5))
    ros.spin_until(lambda: diag_value(diags, "rejected_hook_load") == "1", 20.0, "the hook load refused")
    ros.spin_until(lambda: sum(1 for m in logs if m.level == 30) >= 5, 20.0, "5 rosout warnings")
    text = "\n".join(m.msg for m in logs if m.level == 30)
    for needle in ["drawworks_command.block_velocity = 2.0", "[-1.5, 1.5] m/s", 'drawworks_command.mode = "brake"',
                   "drawworks_command.wob", "drawworks_command.rop = NaN", "whose drill line carries the string"]:
        assert needle in text, (needle, text)
    # Hoist at 0.1 m/s: the bit lifts off and the hook carries the hung
    # weight (hook load + WOB at the start, 122 kN).
    # A reset publishes the initial state again, now that the readers match;
    # at rest its hook load and WOB add up to the hung weight.
    assert ros.call(Trigger, n.topic("reset"), Trigger.Request()).success
    ros.spin_until(lambda: surface and bits, 20.0, "the initial state")
    assert t(surface[0].header.stamp) == 0.0 and t(bits[0].header.stamp) == 0.0, (surface[0], bits[0])
    hung = surface[0].hook_load + bits[0].wob
    pub.publish(DrawworksCommand(mode="velocity", block_velocity=0.1))
    ros.spin_until(lambda: diag_value(diags, "accepted_inputs") == "1", 20.0, "the command taken")
    for _ in range(30):
        step(ros, n, 100)
    ros.spin_until(lambda: surface and t(surface[-1].header.stamp) >= 3.0 - 1e-9, 20.0, "3 s of state")
    late = [m for m in surface if t(m.header.stamp) >= 2.0]
    mean = sum(m.hook_load for m in late) / len(late)
    assert abs(mean / hung - 1) < 0.01, (mean, hung)
    assert bits[-1].wob == 0.0
    ros.spin_until(lambda: diag_value(diags, "drawworks_mode") == "velocity"
                   and diag_value(diags, "block_velocity") == "0.100000", 20.0, "the drawworks in diagnostics")


def test_incidents_are_injected_announced_and_bad_ones_refused(ros, start_node):
    from drillstring_sim.msg import Incident
    from drillstring_sim.srv import InjectIncident
    n = start_node("params/drilling.yaml", ["node.start_paused:=true", "initial.angular_velocity:=15.0"])
    incidents = ros.collect(Incident, n.topic("incidents"), matched=True)
    bits = ros.collect(BitState, n.topic("bit_state"), matched=True)
    for request, needle in [
        (InjectIncident.Request(kind="earthquake"), 'inject_incident.kind = "earthquake"'),
        (InjectIncident.Request(kind="lateral_impulse", value=10.0, depth=100.0), "inject_incident.depth = 100.0"),
        (InjectIncident.Request(kind="formation_change", value=0.0), "inject_incident.value = 0.0"),
        (InjectIncident.Request(kind="sensor_failure", sensor="mud_pit"), 'inject_incident.sensor = "mud_pit"'),
    ]:
        r = ros.call(InjectIncident, n.topic("inject_incident"), request)
        assert not r.success and needle in r.message, (needle, r.message)
    step(ros, n, 500)
    r = ros.call(InjectIncident, n.topic("inject_incident"), InjectIncident.Request(kind="stuck_bit", value=0.0))
    assert r.success and abs(r.sim_time - 0.5) < 1e-9, (r.success, r.message, r.sim_time)
    ros.spin_until(lambda: incidents, 20.0, "the incident announced")
    m = incidents[-1]
    assert m.kind == "stuck_bit" and not m.scripted and abs(t(m.header.stamp) - 0.5) < 1e-9
    for _ in range(10):
        step(ros, n, 100)
    ros.spin_until(lambda: bits and t(bits[-1].header.stamp) >= 1.5 - 1e-9, 20.0, "1 s stuck")
    assert abs(bits[-1].angular_velocity) < 0.05, bits[-1].angular_velocity
