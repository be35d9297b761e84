#!/usr/bin/env python3
"""An impedance-matching stick-slip damper written as a rig-control
prototype: it reads the surface sensors (quill speed and motor torque on
surface_state) and writes the top drive's speed setpoint, leaving the
drive's stiff speed loop to track it (controller stiff_pi).

The string torque T_s comes from the torque sub under the quill
(surface_state.string_torque). The setpoint is
Omega_set - (T_s - mean T_s) / zeta: the top then behaves as an endless
pipe above the string, so the torsional wave that the bit's stick-slip
sends up is absorbed instead of reflected, and the slow mean holds the
mean speed at Omega_set (the same law as the node's built-in z_torque,
docs/rig.md). zeta = J_p sqrt(G rho) is the top pipe's torsional impedance.

  python examples/impedance_damper.py --namespace /drillstring --speed 6.283

The defaults fit params/stick_slip.yaml (5 in pipe: zeta = 311.7 N m s/rad,
a 6.5 s stick-slip period). The node's setpoint ramp
must let the setpoint move: start it with -p top_drive.max_acceleration:=20.0.
"""

import argparse
import math

import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from drillstring_sim.msg import SpeedSetpoint, SurfaceState


class ImpedanceDamper:
    def __init__(self, node, args):
        self.args = args
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)
        ns = args.namespace.rstrip("/")
        self.pub = node.create_publisher(SpeedSetpoint, f"{ns}/speed_setpoint", qos)
        node.create_subscription(SurfaceState, f"{ns}/surface_state", self.on_surface, qos)
        self.last = None  # sim time of the previous sample
        self.mean = None  # slow mean of the string torque (N m)
        self.started = None

    def on_surface(self, m):
        now = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        if self.last is None or now <= self.last:
            self.last = now
            return
        dt, self.last = now - self.last, now
        torque = m.string_torque
        if self.mean is None:
            self.mean, self.started = torque, now
        # First-order low pass over one stick-slip period.
        self.mean += (1.0 - math.exp(-dt / self.args.period)) * (torque - self.mean)
        setpoint = self.args.speed - (torque - self.mean) / self.args.zeta
        self.pub.publish(SpeedSetpoint(speed=setpoint, controller="stiff_pi"))

    def done(self):
        return (self.args.duration > 0 and self.started is not None
                and self.last - self.started >= self.args.duration)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--namespace", default="/drillstring")
    p.add_argument("--speed", type=float, default=2 * math.pi, help="mean quill speed (rad/s)")
    p.add_argument("--zeta", type=float, default=311.7, help="torsional impedance of the top pipe (N m s/rad)")
    p.add_argument("--period", type=float, default=6.5, help="stick-slip period: the mean's time constant (s)")
    p.add_argument("--duration", type=float, default=0.0, help="stop after this much sim time (0: run on)")
    args = p.parse_args()
    rclpy.init()
    node = rclpy.create_node("impedance_damper")
    damper = ImpedanceDamper(node, args)
    try:
        while rclpy.ok() and not damper.done():
            rclpy.spin_once(node, timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
