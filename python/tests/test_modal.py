"""`Model.modal` equals `flexarm modal --json`; its mode shapes solve K φ = ω² M φ with the
model's own M and K and are mass-normalised."""

import numpy as np
import pytest

import flexarm
from conftest import assert_agrees


def without_shapes(report):
    return {
        key: ({k: v for k, v in value.items() if k != "mode_shapes"} if isinstance(value, dict) else value)
        for key, value in report.items()
    }


@pytest.mark.parametrize(
    "modes, theta2, payload", [(1, 0.0, 0.0), (2, 0.0, 0.0), (2, 0.7, 0.05), (3, -1.2, 0.1)]
)
def test_modal_equals_the_cli_json(cli, modes, theta2, payload):
    model = flexarm.Model(modes_per_link=modes, payload_kg=payload)
    report = without_shapes(model.modal(theta2=theta2))
    expected = cli.json(
        "modal", "--modes", str(modes), "--payload-kg", repr(payload), "--theta2", repr(theta2)
    )
    assert report.keys() == expected.keys()
    assert_agrees(report["max_stable_step_s"], expected["max_stable_step_s"])
    for hubs in ("hubs_free", "hubs_clamped"):
        assert report[hubs].keys() == expected[hubs].keys()
        for key, values in expected[hubs].items():
            if key == "modes":
                # One record per mode: the same fields, `None` (JSON null) where the mode is
                # overdamped.
                assert len(report[hubs][key]) == len(values)
                for record, expected_record in zip(report[hubs][key], values):
                    assert record.keys() == expected_record.keys()
                    for field, value in expected_record.items():
                        if value is None:
                            assert record[field] is None, (hubs, field)
                        else:
                            assert_agrees(record[field], value)
            else:
                assert_agrees(report[hubs][key], values)


@pytest.mark.parametrize("theta2", [0.0, 0.9])
def test_mode_shapes_solve_the_generalised_eigenproblem(theta2):
    model = flexarm.Model(payload_kg=0.05)
    modal = model.modal(theta2=theta2)
    q = np.zeros(model.dof)
    q[1] = theta2
    mass, stiffness = model.mass_matrix(q), model.stiffness
    for hubs in ("hubs_free", "hubs_clamped"):
        shapes = modal[hubs]["mode_shapes"]
        frequencies = modal[hubs]["undamped_hz"]
        assert shapes.shape == (len(frequencies), model.dof)
        for shape, frequency in zip(shapes, frequencies):
            omega_squared = (2 * np.pi * frequency) ** 2
            if hubs == "hubs_free":
                # The hub angles follow the flexible motion (rigid rows of M φ vanish), so
                # the full K φ = ω² M φ holds.
                assert_agrees(stiffness @ shape, omega_squared * (mass @ shape), tolerance=1e-9)
                assert_agrees(shape @ mass @ shape, 1.0)
            else:
                assert np.all(shape[:2] == 0.0)
                flexible = slice(2, None)
                assert_agrees(
                    stiffness[flexible, flexible] @ shape[flexible],
                    omega_squared * (mass[flexible, flexible] @ shape[flexible]),
                    tolerance=1e-9,
                )
                assert_agrees(shape[flexible] @ mass[flexible, flexible] @ shape[flexible], 1.0)
