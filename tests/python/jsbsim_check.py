"""Flies an exported aerosens aerodynamics section in JSBSim and prints what JSBSim computes.

Usage: python3 jsbsim_check.py AERO_XML CHORD_FT SPAN_FT

Builds the minimal aircraft of jsbsim_aircraft.py around the exported <aerodynamics>, sets a few initial conditions (altitude, true airspeed, alpha, pitch rate), runs the
initial condition and prints one JSON object per line per case: the state JSBSim's functions
read (aero/alpha-rad, velocities/q-aero-rad_sec, aero/alphadot-rad_sec, aero/ci2vel) and the
coefficients it computed (aero/coefficient/CL_total, CD_total, Cm_total). The caller compares
them with the reduced-order model at the same state.

It also checks JSBSim's own side: aero/ci2vel = cbar / (2 V), the LIFT, DRAG and PITCH axes
carry qbar S C (and qbar S cbar Cm) into JSBSim's wind-axis forces and body pitching moment.
"""

import json
import math
import sys

from jsbsim_aircraft import aircraft, load


# (altitude ft, true airspeed ft/s, alpha deg, pitch rate rad/s)
CASES = [
    (1000.0, 100.0, 2.0, 0.0),
    (1000.0, 120.0, 4.5, 0.8),
    (5000.0, 90.0, -1.0, -0.5),
]


def close(a, b, rel=1e-12):
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def main():
    aero_xml, chord, span = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    with aircraft(aero_xml, chord, span) as root:
        for altitude, vt, alpha_deg, q in CASES:
            fdm = load(root)
            fdm["ic/h-sl-ft"] = altitude
            fdm["ic/vt-fps"] = vt
            fdm["ic/alpha-deg"] = alpha_deg
            fdm["ic/q-rad_sec"] = q
            fdm.run_ic()
            state = {
                name: fdm[name]
                for name in [
                    "aero/alpha-rad",
                    "velocities/q-aero-rad_sec",
                    "aero/alphadot-rad_sec",
                    "aero/ci2vel",
                    "aero/coefficient/CL_total",
                    "aero/coefficient/CD_total",
                    "aero/coefficient/Cm_total",
                ]
            }
            qbar, area, cbar = fdm["aero/qbar-psf"], fdm["metrics/Sw-sqft"], fdm["metrics/cbarw-ft"]
            assert close(area, chord * span) and close(cbar, chord), (area, cbar)
            assert close(state["aero/ci2vel"], cbar / (2.0 * fdm["velocities/vt-fps"])), state
            lift = qbar * area * state["aero/coefficient/CL_total"]
            drag = qbar * area * state["aero/coefficient/CD_total"]
            moment = qbar * area * cbar * state["aero/coefficient/Cm_total"]
            assert close(fdm["aero/force/L_total"], lift), (fdm["aero/force/L_total"], lift)
            assert close(fdm["aero/force/D_total"], drag)
            assert close(fdm["aero/moment/m_total"], moment)
            # The axes reach JSBSim's totals: pitching moment about the CG (= AERORP here),
            # positive nose up, and body-axis forces (z down) from lift and drag in wind axes.
            assert close(fdm["moments/m-aero-lbsft"], moment, 1e-9), (fdm["moments/m-aero-lbsft"], moment)
            alpha = state["aero/alpha-rad"]
            fx = -drag * math.cos(alpha) + lift * math.sin(alpha)
            fz = -lift * math.cos(alpha) - drag * math.sin(alpha)
            assert abs(fdm["forces/fbx-aero-lbs"] - fx) <= 1e-9 * (abs(lift) + abs(drag)), (fdm["forces/fbx-aero-lbs"], fx)
            assert abs(fdm["forces/fbz-aero-lbs"] - fz) <= 1e-9 * (abs(lift) + abs(drag)), (fdm["forces/fbz-aero-lbs"], fz)
            print(json.dumps(state))


if __name__ == "__main__":
    main()
