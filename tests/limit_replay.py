"""Replay a polebench witness (RUNS/limit/<axis>_witness.json) with CartPole-v1's step written
out as gymnasium writes it (the "euler" branch, same constants, same operation order), in plain
Python floats: a second implementation of the plant, independent of the Rust one. Exits non-zero
unless all 500 steps stay alive and every state matches the file bit for bit."""
import json, math, sys
w = json.load(open(sys.argv[1]))
gravity, masscart, masspole = 9.8, 1.0, 0.1
total_mass = masspole + masscart; length = 0.5; polemass_length = masspole * length
force_mag, tau = 10.0, 0.02
theta_threshold_radians = 12 * 2 * math.pi / 360; x_threshold = 2.4
x, x_dot, theta, theta_dot = w["start"]
for t, a in enumerate(w["actions"]):
    force = force_mag if a == 1 else -force_mag
    costheta = math.cos(theta); sintheta = math.sin(theta)
    temp = (force + polemass_length * theta_dot**2 * sintheta) / total_mass
    thetaacc = (gravity * sintheta - costheta * temp) / (length * (4.0 / 3.0 - masspole * costheta**2 / total_mass))
    xacc = temp - polemass_length * thetaacc * costheta / total_mass
    x = x + tau * x_dot; x_dot = x_dot + tau * xacc; theta = theta + tau * theta_dot; theta_dot = theta_dot + tau * thetaacc
    term = x < -x_threshold or x > x_threshold or theta < -theta_threshold_radians or theta > theta_threshold_radians
    assert not term, f"terminated at step {t+1}"
    assert [x, x_dot, theta, theta_dot] == w["states"][t], f"state {t+1} differs"
print(sys.argv[1], "ok: 500 steps, bit-identical, never terminated")
