"""The FMU of `flexarm fmu`, run by FMPy: it validates, its Co-Simulation reproduces `flexarm
simulate` (RK4 at 1 ms) to 1e-9, its Model Exchange under FMPy's CVode reproduces `flexarm
simulate --step 0.0001` to 1e-6, a payload set as a parameter gives `flexarm simulate
--payload-kg`'s run, instances are independent and reset, and bad calls return fmi2Error with
a logged message instead of crashing.

The FMU's shared library is the `fmu` crate's, built beside the `flexarm` command by the
session's one release build (conftest.py)."""

import ctypes
import io
import subprocess
import sys

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy
from fmpy.validation import validate_fmu

FMI2_ERROR = 3


@pytest.fixture(scope="session")
def arm_fmu(cli, tmp_path_factory):
    """The FMU of the repository's paper spec (2 modes per link, physical tip loads)."""
    path = tmp_path_factory.mktemp("fmu") / "arm.fmu"
    message = cli.stdout("fmu", "--out", str(path))
    assert message.startswith(f"wrote {path} (")
    return path


@pytest.fixture(scope="session")
def unzipped(arm_fmu, tmp_path_factory):
    """The FMU's description and its extracted folder."""
    return read_model_description(str(arm_fmu)), extract(str(arm_fmu), str(tmp_path_factory.mktemp("unzipped")))


def simulate_csv(cli, *args):
    """`flexarm simulate ARGS` as an array, one row per sample (t, Q, Q̇, τ, a1, a2, energy)."""
    return np.loadtxt(io.StringIO(cli.stdout("simulate", *args)), delimiter=",", skiprows=1)


def held_torque_signal(run):
    """The run's torque as FMPy's input signal: one row per sample at 1 ms, the torque held
    over the step that starts there."""
    signal = np.zeros(len(run), dtype=[("time", float), ("tau1", float), ("tau2", float)])
    signal["time"], signal["tau1"], signal["tau2"] = run[:, 0], run[:, -5], run[:, -4]
    return signal


def switching_signal(run):
    """The run's torque as a piecewise-constant signal: a row at the start, two rows (before
    and after) at each instant where the held torque changes, a row at the end; FMPy's Model
    Exchange treats the repeated times as events."""
    t, tau = run[:, 0], run[:, -5:-3]
    rows = [(t[0], *tau[0])]
    for k in np.flatnonzero(np.any(tau[1:] != tau[:-1], axis=1)) + 1:
        rows += [(t[k], *tau[k - 1]), (t[k], *tau[k])]
    rows.append((t[-1], *tau[-1]))
    return np.array(rows, dtype=[("time", float), ("tau1", float), ("tau2", float)])


def test_fmpy_validate_finds_no_problem(arm_fmu):
    assert validate_fmu(str(arm_fmu)) == []
    result = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(arm_fmu)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "No problems found" in result.stdout


def test_the_description_has_the_inputs_states_and_outputs(unzipped):
    description, _ = unzipped
    names = lambda causality: [v.name for v in description.modelVariables if v.causality == causality]
    assert names("input") == ["tau1", "tau2"]
    assert names("output") == ["theta1", "theta2", "v1", "v2", "p2x", "p2y", "p3x", "p3y", "a1", "a2"]
    assert names("parameter") == ["payload_mass", "payload_inertia", "gravity", "damping_sqrt_stiffness_factor", "max_step"]
    states = [d.variable.derivative.name for d in description.derivatives]
    coordinates = ["theta1", "theta2", "q11", "q12", "q21", "q22"]
    assert states == coordinates + [f"d{name}" for name in coordinates]
    assert description.modelExchange is not None and description.coSimulation is not None


def test_co_simulation_of_the_bang_bang_equals_flexarm_simulate(cli, arm_fmu):
    run = simulate_csv(cli)
    result = simulate_fmu(str(arm_fmu), fmi_type="CoSimulation", stop_time=5.0, output_interval=1e-3,
                          input=held_torque_signal(run), output=["theta1", "theta2", "a1", "a2"])
    assert np.array_equal(result["time"], run[:, 0])
    for name, column in [("theta1", 1), ("theta2", 2)]:
        assert np.max(np.abs(result[name] - run[:, column])) <= 1e-9, name


def test_model_exchange_under_cvode_equals_flexarm_simulate_at_a_tenth_of_a_millisecond(cli, arm_fmu):
    run = simulate_csv(cli, "--step", "0.0001")
    result = simulate_fmu(str(arm_fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                          stop_time=5.0, output_interval=1e-3, input=switching_signal(run), output=["theta1", "theta2"])
    # The output grid, each switching instant once (FMPy records it before and after the event).
    samples = run[::10]
    rows = np.searchsorted(result["time"], samples[:, 0] - 1e-12)
    assert np.allclose(result["time"][rows], samples[:, 0], rtol=0, atol=1e-12)
    for name, column in [("theta1", 1), ("theta2", 2)]:
        assert np.max(np.abs(result[name][rows] - samples[:, column])) <= 1e-6, name


def test_a_payload_set_as_parameter_gives_flexarm_simulate_payload_kg(cli, arm_fmu):
    run = simulate_csv(cli, "--payload-kg", "0.1", "--duration", "2.5")
    result = simulate_fmu(str(arm_fmu), fmi_type="CoSimulation", stop_time=2.5, output_interval=1e-3,
                          start_values={"payload_mass": 0.1}, input=held_torque_signal(run),
                          output=["theta1", "theta2", "a1", "a2"])
    empty = simulate_csv(cli, "--payload-kg", "0", "--duration", "2.5")
    assert np.max(np.abs(empty[:, 1] - run[:, 1])) > 1e-2  # the payload matters
    for name, column in [("theta1", 1), ("theta2", 2)]:
        assert np.max(np.abs(result[name] - run[:, column])) <= 1e-9, name
    # a1, a2 depend on the torque: at a switching instant FMPy records them before it sets
    # the new torque, the CSV after; everywhere else they agree.
    switched = np.zeros(len(run), dtype=bool)
    switched[1:] = np.any(run[1:, -5:-3] != run[:-1, -5:-3], axis=1)
    assert switched.sum() == 2
    for name, column in [("a1", -3), ("a2", -2)]:
        assert np.max(np.abs(result[name] - run[:, column])[~switched]) <= 1e-9, name


class Logged:
    """FMI callbacks whose logger records (status, message)."""

    def __init__(self):
        self.messages = []
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        addLoggerProxy(ctypes.byref(self.callbacks))

    def _log(self, component, name, status, category, message):
        self.messages.append((status, message.decode()))

    def last_error(self):
        errors = [message for status, message in self.messages if status == FMI2_ERROR]
        return errors[-1] if errors else None


def instance(unzipped, kind=FMU2Slave, name="arm", guid=None):
    description, folder = unzipped
    fmu = kind(guid=guid or description.guid, unzipDirectory=folder,
               modelIdentifier=description.coSimulation.modelIdentifier, instanceName=name)
    logged = Logged()
    fmu.instantiate(callbacks=logged.callbacks)
    return fmu, logged


def references(unzipped, *names):
    description, _ = unzipped
    by_name = {v.name: v.valueReference for v in description.modelVariables}
    return [by_name[name] for name in names]


def step_bang_bang(fmu, unzipped, steps):
    """`steps` communication steps of 1 ms under the paper's bang-bang; θ after each."""
    tau, theta = references(unzipped, "tau1", "tau2"), references(unzipped, "theta1", "theta2")
    record = []
    for k in range(steps):
        t = k * 1e-3
        torque = 0.2 if t < 1.0 else -0.2 if t < 2.0 else 0.0
        fmu.setReal(tau, [torque, torque])
        fmu.doStep(t, 1e-3)
        record.append(fmu.getReal(theta))
    return np.array(record)


def initialised(fmu):
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    return fmu


def test_two_instances_are_independent_and_reset_restarts_one(unzipped, cli):
    first, _ = instance(unzipped, name="first")
    second, _ = instance(unzipped, name="second")
    for fmu in (first, second):
        initialised(fmu)
    second.setReal(references(unzipped, "payload_mass"), [0.1])
    for fmu in (first, second):
        fmu.exitInitializationMode()
    # Interleaved steps: each instance follows its own arm.
    record_first, record_second = [], []
    for k in range(300):
        record_first.append(step_bang_bang_at(first, unzipped, k))
        record_second.append(step_bang_bang_at(second, unzipped, k))
    alone = simulate_csv(cli, "--duration", "0.3")
    heavy = simulate_csv(cli, "--duration", "0.3", "--payload-kg", "0.1")
    assert np.array_equal(np.array(record_first), alone[1:, 1:3])
    assert np.array_equal(np.array(record_second), heavy[1:, 1:3])
    # Reset: back to rest and to the description's payload, and the same run again.
    second.reset()
    initialised(second)
    assert second.getReal(references(unzipped, "payload_mass", "theta1")) == [0.0, 0.0]
    second.exitInitializationMode()
    assert np.array_equal(step_bang_bang(second, unzipped, 300), alone[1:, 1:3])
    for fmu in (first, second):
        fmu.terminate()
        fmu.freeInstance()


def step_bang_bang_at(fmu, unzipped, k):
    tau, theta = references(unzipped, "tau1", "tau2"), references(unzipped, "theta1", "theta2")
    t = k * 1e-3
    torque = 0.2 if t < 1.0 else -0.2 if t < 2.0 else 0.0
    fmu.setReal(tau, [torque, torque])
    fmu.doStep(t, 1e-3)
    return fmu.getReal(theta)


def failing(logged, call, *args):
    """Calls `call(*args)`, which must fail with fmi2Error; its logged message."""
    with pytest.raises(FMICallException) as raised:
        call(*args)
    assert raised.value.status == FMI2_ERROR
    return logged.last_error()


def test_bad_calls_return_fmi2error_with_a_message(unzipped):
    fmu, logged = instance(unzipped)
    payload, theta1, a1 = references(unzipped, "payload_mass", "theta1", "a1")
    # Calls in the wrong state.
    assert failing(logged, fmu.doStep, 0.0, 1e-3) == "fmi2DoStep is not allowed in the state Instantiated"
    assert failing(logged, fmu.exitInitializationMode) == (
        "fmi2ExitInitializationMode is not allowed in the state Instantiated")
    # A negative payload is refused, naming the field, and the old value stays.
    initialised(fmu)
    message = failing(logged, fmu.setReal, [payload], [-0.1])
    assert message.startswith("fmi2SetReal: payload_mass = -0.1 is invalid: ") and "payload.mass" in message
    assert fmu.getReal([payload]) == [0.0]
    # Wrong value references, a calculated variable, an Integer that does not exist.
    assert failing(logged, fmu.getReal, [9999]) == "fmi2GetReal: no Real variable has the value reference 9999"
    assert failing(logged, fmu.setReal, [a1], [1.0]).startswith("fmi2SetReal: a1 (value reference")
    assert failing(logged, fmu.getInteger, [0]) == "fmi2GetInteger: no Integer variable has the value reference 0"
    fmu.exitInitializationMode()
    assert "after initialisation" in failing(logged, fmu.setReal, [payload], [0.05])
    # A communication point that is not the instance's time, a non-positive step.
    assert "is not the instance's time" in failing(logged, fmu.doStep, 0.5, 1e-3)
    assert "must be positive" in failing(logged, fmu.doStep, 0.0, -1e-3)
    # Null pointers return fmi2Error; a null instance has no logger to tell.
    value = (ctypes.c_double * 1)()
    assert fmu.dll.fmi2GetReal(fmu.component, None, 1, value) == FMI2_ERROR
    assert logged.last_error() == "fmi2GetReal: the argument vr is a null pointer"
    assert fmu.dll.fmi2GetReal(None, None, 1, None) == FMI2_ERROR
    # A Model Exchange function on a Co-Simulation instance; an unsupported capability.
    get_derivatives = fmu.dll.fmi2GetDerivatives  # not bound by FMPy for Co-Simulation
    get_derivatives.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double), ctypes.c_size_t]
    assert get_derivatives(fmu.component, value, 1) == FMI2_ERROR
    assert logged.last_error() == (
        "fmi2GetDerivatives belongs to Model Exchange, and this instance was created for Co-Simulation")
    state = ctypes.c_void_p()
    assert fmu.dll.fmi2GetFMUstate(fmu.component, ctypes.byref(state)) == FMI2_ERROR
    # The instance still works after all of them.
    fmu.setReal(references(unzipped, "tau1"), [0.2])
    fmu.doStep(0.0, 1e-3)
    assert fmu.getReal([theta1])[0] > 0.0
    fmu.terminate()
    fmu.freeInstance()


def test_model_exchange_refuses_a_wrong_state_count_and_a_wrong_guid(unzipped):
    fmu, logged = instance(unzipped, kind=FMU2Model)
    initialised(fmu)
    fmu.exitInitializationMode()
    derivatives = (ctypes.c_double * 5)()
    assert fmu.dll.fmi2GetDerivatives(fmu.component, derivatives, 5) == FMI2_ERROR
    assert logged.last_error() == "fmi2GetDerivatives: expected 12 state derivatives, got 5"
    fmu.terminate()
    fmu.freeInstance()
    with pytest.raises(Exception, match="Failed to instantiate model"):
        instance(unzipped, guid="{00000000-0000-0000-0000-000000000000}")


def test_the_readme_fmu_example_gives_flexarm_simulate_theta(cli, arm_fmu, tmp_path, monkeypatch, capsys):
    from test_readme import run_example, section_blocks

    (commands,) = section_blocks("README.md", "Use in Simulink, Modelica tools and Python (FMI)", "sh")
    assert "--out arm.fmu" in commands
    (example,) = section_blocks("README.md", "Use in Simulink, Modelica tools and Python (FMI)", "python")
    monkeypatch.chdir(tmp_path)
    cli_fmu = tmp_path / "arm.fmu"
    # The README's command, with the checkout's spec (the command runs from the repository root).
    cli.stdout("fmu", "--payload-kg", "0.1", "--out", str(cli_fmu))
    names = run_example(example, "README.md")
    run = simulate_csv(cli, "--payload-kg", "0.1")
    assert np.max(np.abs(names["run"]["theta1"] - run[:, 1])) <= 1e-9
    assert np.max(np.abs(names["run"]["theta2"] - run[:, 2])) <= 1e-9
    assert capsys.readouterr().out == f"{float(names['run']['theta1'][-1])} {float(names['run']['theta2'][-1])}\n"


def test_flexarm_fmu_names_a_missing_library_and_a_bad_payload(cli, tmp_path):
    out = str(tmp_path / "arm.fmu")
    missing = str(tmp_path / "libnothing.so")
    assert cli.error("fmu", "--library", missing, "--out", out) == (
        f"the FMU's shared library {missing} does not exist: build it with "
        "`cargo build --release -p fmu` (it is looked for beside the flexarm executable unless "
        "--library names it)"
    )
    assert "payload.mass" in cli.error("fmu", "--payload-kg", "-0.1", "--out", out)
    assert not (tmp_path / "arm.fmu").exists()


def test_directional_derivatives_are_flexarm_linearise_and_the_slopes_of_the_derivatives(cli, unzipped):
    from conftest import assert_agrees, numbers

    description, _ = unzipped
    assert description.modelExchange.providesDirectionalDerivative
    fmu, _ = instance(unzipped, kind=FMU2Model)
    initialised(fmu)
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    q = np.array([0.4, -0.3, 0.01, -0.002, 0.008, 0.001])
    qd = np.array([1.2, -0.7, 0.05, 0.3, -0.2, 0.1])
    tau = [0.15, -0.05]
    fmu.setContinuousStates((ctypes.c_double * 12)(*q, *qd), 12)
    fmu.setReal(references(unzipped, "tau1", "tau2"), tau)
    coordinates = ["theta1", "theta2", "q11", "q12", "q21", "q22"]
    states = references(unzipped, *coordinates, *[f"d{name}" for name in coordinates])
    derivatives = references(unzipped, *[f"d{name}" for name in coordinates], *[f"dd{name}" for name in coordinates])
    outputs = ["theta1", "theta2", "v1", "p3x", "a1", "a2"]
    knowns = states + references(unzipped, "tau1", "tau2")
    unknowns = derivatives + references(unzipped, *outputs)
    # Column by column: the Jacobian [[A, B], [C, D]].
    jacobian = np.array([fmu.getDirectionalDerivative(unknowns, [k], [1.0]) for k in knowns]).T
    linear = cli.json("linearise", "--q", numbers(q), "--qdot", numbers(qd), "--tau", numbers(tau),
                      "--outputs", ",".join(outputs))
    expected = np.block([[np.array(linear["A"]), np.array(linear["B"])],
                         [np.array(linear["C"]), np.array(linear["D"])]])
    assert_agrees(jacobian, expected, 1e-12)
    # A seed along several knowns at once is the sum of the columns.
    seed = np.linspace(-1.0, 1.0, len(knowns))
    assert_agrees(fmu.getDirectionalDerivative(unknowns, knowns, list(seed)), jacobian @ seed, 1e-12)

    # The other route: central differences of fmi2GetDerivatives along each state.
    def derivative_at(x):
        fmu.setContinuousStates((ctypes.c_double * 12)(*x), 12)
        dx = (ctypes.c_double * 12)()
        fmu.getDerivatives(dx, 12)
        return np.array(dx)

    x = np.concatenate([q, qd])
    h = 1e-6
    slopes = np.array([(derivative_at(x + h * e) - derivative_at(x - h * e)) / (2 * h) for e in np.eye(12)]).T
    assert_agrees(jacobian[:12, :12], slopes, 1e-6)
    # A known that is neither a state nor an input is refused.
    with pytest.raises(FMICallException):
        fmu.getDirectionalDerivative(unknowns[:1], references(unzipped, "payload_mass"), [1.0])
    fmu.terminate()
    fmu.freeInstance()


def test_a_communication_step_of_several_internal_steps_is_as_many_rk4_steps(cli, arm_fmu):
    run = simulate_csv(cli, "--duration", "2.5")
    # 10 ms communication steps, 1 ms internal steps (the torque switches on the 10 ms grid).
    signal = held_torque_signal(run)[::10]
    result = simulate_fmu(str(arm_fmu), fmi_type="CoSimulation", stop_time=2.5, output_interval=1e-2,
                          input=signal, output=["theta1", "theta2"])
    assert len(result) == 251
    for name, column in [("theta1", 1), ("theta2", 2)]:
        assert np.max(np.abs(result[name] - run[::10, column])) <= 1e-9, name
    # max_step = 0.1 ms: ten RK4 steps per 1 ms communication step, as `--step 0.0001`.
    fine = simulate_csv(cli, "--duration", "2.5", "--step", "0.0001")
    result = simulate_fmu(str(arm_fmu), fmi_type="CoSimulation", stop_time=2.5, output_interval=1e-3,
                          start_values={"max_step": 1e-4}, input=held_torque_signal(run),
                          output=["theta1", "theta2"])
    for name, column in [("theta1", 1), ("theta2", 2)]:
        assert np.max(np.abs(result[name] - fine[::10, column])) <= 1e-9, name
