"""Drives an aerosens FMU with FMPy, the way a simulation master does, and prints what it sees.

Usage:
  python3 fmu_check.py validate FMU
      prints the problems FMPy's validate_fmu finds, one JSON list.
  python3 fmu_check.py pitch FMU INPUTS_CSV DT OUT_CSV
      feeds the motion inputs of each row of INPUTS_CSV (t, V, alpha, alpha_dot, q, q_dot; the
      first row is the start) held over steps of DT, and writes t and every output per step.
  python3 fmu_check.py free-pitch FMU INERTIA STIFFNESS REST_RAD RELEASE_RAD V DT STEPS OUT_CSV
      a free-to-pitch rig, I theta'' = q_inf Cm - K (theta - rest), written here and coupled to
      the FMU through its rigid-body inputs with the predictor-corrector of aerosens' native
      coupling (loads extrapolated 2 L^n - L^(n-1) for the flow step, corrected with the loads
      at the end; loads linear over a step; RK4 with 64 sub-steps for the structure); writes
      t, theta, Cm per step.
  python3 fmu_check.py errors FMU DT
      bad calls through FMI; prints one JSON object per check: the call, the status it raised
      and the message the FMU logged.
"""

import csv
import json
import math
import sys

from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
from fmpy.validation import validate_fmu

MESSAGES = []


def _logger(component, instance_name, status, category, message):
    MESSAGES.append(message.decode())


def open_fmu(path):
    """Instantiates the FMU with a logger that keeps the messages; returns (fmu, value refs)."""
    description = read_model_description(path)
    fmu = FMU2Slave(
        guid=description.guid,
        unzipDirectory=extract(path),
        modelIdentifier=description.coSimulation.modelIdentifier,
        instanceName="check",
    )
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(_logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    open_fmu.callbacks = callbacks  # kept alive with the instance
    fmu.instantiate(callbacks=callbacks)
    refs = {v.name: v.valueReference for v in description.modelVariables}
    outputs = [v.name for v in description.modelVariables if v.causality == "output"]
    return fmu, refs, outputs


def set_inputs(fmu, refs, values):
    names = list(values)
    fmu.setReal([refs[n] for n in names], [values[n] for n in names])


def pitch(path, inputs_csv, dt, out_csv):
    with open(inputs_csv) as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    fmu, refs, outputs = open_fmu(path)
    motion = ["V", "alpha", "alpha_dot", "q", "q_dot"]
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    set_inputs(fmu, refs, {n: rows[0][n] for n in motion})
    fmu.exitInitializationMode()
    with open(out_csv, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["t"] + outputs)
        t = 0.0
        writer.writerow([repr(t)] + [repr(x) for x in fmu.getReal([refs[name] for name in outputs])])
        for n, row in enumerate(rows[1:]):
            set_inputs(fmu, refs, {k: row[k] for k in motion})
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=dt)
            t = (n + 1) * dt
            writer.writerow([repr(t)] + [repr(x) for x in fmu.getReal([refs[name] for name in outputs])])
    fmu.terminate()
    fmu.freeInstance()


def rk4(theta, rate, moment0, moment1, dt, inertia, stiffness, rest):
    """The rig from (theta, rate) over dt under an aerodynamic moment linear from moment0 to
    moment1."""
    substeps = 64
    h = dt / substeps

    def f(s, th, om):
        m = moment0 + (moment1 - moment0) * s / dt
        return om, (m - stiffness * (th - rest)) / inertia

    for k in range(substeps):
        s = k * h
        a1, b1 = f(s, theta, rate)
        a2, b2 = f(s + h / 2, theta + h / 2 * a1, rate + h / 2 * b1)
        a3, b3 = f(s + h / 2, theta + h / 2 * a2, rate + h / 2 * b2)
        a4, b4 = f(s + h, theta + h * a3, rate + h * b3)
        theta += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        rate += h / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
    return theta, rate


def free_pitch(path, inertia, stiffness, rest, release, v, dt, steps, out_csv):
    fmu, refs, _ = open_fmu(path)
    q_inf = 0.5 * v * v
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setBoolean([refs["rigid_body_inputs"]], [True])
    theta, rate = rest + release, 0.0
    set_inputs(fmu, refs, {"V": v, "theta": theta, "theta_dot": 0.0, "theta_ddot": 0.0})
    fmu.exitInitializationMode()
    cm = fmu.getReal([refs["Cm"]])[0]
    moment, previous = q_inf * cm, None
    history = [(0.0, theta, cm)]
    for n in range(steps):
        predicted = moment if previous is None else 2 * moment - previous
        th, om = rk4(theta, rate, moment, predicted, dt, inertia, stiffness, rest)
        acceleration = (predicted - stiffness * (th - rest)) / inertia
        set_inputs(fmu, refs, {"theta": th, "theta_dot": om, "theta_ddot": acceleration})
        fmu.doStep(currentCommunicationPoint=n * dt, communicationStepSize=dt)
        cm = fmu.getReal([refs["Cm"]])[0]
        end = q_inf * cm
        theta, rate = rk4(theta, rate, moment, end, dt, inertia, stiffness, rest)
        previous, moment = moment, end
        history.append(((n + 1) * dt, theta, cm))
    fmu.terminate()
    fmu.freeInstance()
    with open(out_csv, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["t", "theta", "cm"])
        for row in history:
            writer.writerow([repr(x) for x in row])


def errors(path, dt):
    fmu, refs, _ = open_fmu(path)

    def check(name, call):
        MESSAGES.clear()
        try:
            call()
            status = "ok"
        except FMICallException as e:
            status = {3: "error", 4: "fatal"}.get(e.status, str(e.status))
        print(json.dumps({"check": name, "status": status, "messages": list(MESSAGES)}))

    check("step before initialisation", lambda: fmu.doStep(0.0, dt))
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    check("unknown value reference", lambda: fmu.setReal([9999], [0.1]))
    check("NaN input", lambda: fmu.setReal([refs["alpha"]], [float("nan")]))
    alpha = fmu.getReal([refs["alpha"]])[0]
    print(json.dumps({"check": "alpha kept", "value": alpha}))
    fmu.exitInitializationMode()
    check("unknown output", lambda: fmu.getReal([9999]))
    check("parameter after initialisation", lambda: fmu.setInteger([refs["inner_iterations"]], [3]))
    check("supersonic speed", lambda: (fmu.setReal([refs["V"]], [1.5]), fmu.doStep(0.0, dt)))
    fmu.setReal([refs["V"]], [0.5])
    check("step after the failed one", lambda: fmu.doStep(0.0, dt))
    # A master that rejects a step: save, step, restore, step again.
    state = fmu.getFMUstate()
    fmu.setReal([refs["alpha"]], [alpha + 0.01])
    fmu.doStep(dt, dt)
    first = fmu.getReal([refs["Cl"], refs["Cm"], refs["Cl_q"]])
    fmu.doStep(2 * dt, dt)
    fmu.setFMUstate(state)
    restored_alpha = fmu.getReal([refs["alpha"]])[0]
    fmu.setReal([refs["alpha"]], [alpha + 0.01])
    fmu.doStep(dt, dt)
    again = fmu.getReal([refs["Cl"], refs["Cm"], refs["Cl_q"]])
    # The same through a serialized state, as a master that stores states would.
    serialized = fmu.serializeFMUstate(state)
    fmu.freeFMUstate(state)
    state = fmu.deSerializeFMUstate(serialized)
    fmu.doStep(2 * dt, dt)
    fmu.setFMUstate(state)
    fmu.setReal([refs["alpha"]], [alpha + 0.01])
    fmu.doStep(dt, dt)
    from_bytes = fmu.getReal([refs["Cl"], refs["Cm"], refs["Cl_q"]])
    fmu.freeFMUstate(state)
    print(json.dumps({"check": "redo after restore", "first": first, "again": again,
                      "from_bytes": from_bytes, "restored_alpha": restored_alpha,
                      "serialized_bytes": len(serialized)}))
    check("foreign serialized state", lambda: fmu.deSerializeFMUstate(b"not a state"))
    fmu.terminate()
    check("step after terminate", lambda: fmu.doStep(3 * dt, dt))
    fmu.freeInstance()


def main(argv):
    mode, path = argv[1], argv[2]
    if mode == "validate":
        print(json.dumps(validate_fmu(path)))
    elif mode == "pitch":
        pitch(path, argv[3], float(argv[4]), argv[5])
    elif mode == "free-pitch":
        numbers = [float(x) for x in argv[3:9]]
        free_pitch(path, *numbers, int(argv[9]), argv[10])
    elif mode == "errors":
        errors(path, float(argv[3]))
    else:
        sys.exit(f"unknown mode {mode}")


if __name__ == "__main__":
    main(sys.argv)
