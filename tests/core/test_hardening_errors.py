"""Issue 13.5: every error rda_core raises on purpose derives from RDAError."""

import inspect
import re
from pathlib import Path

import pytest

import rda_core.design as rd
import rda_core.errors as errors
from rda_core.errors import RDAError

ROOT = Path(__file__).resolve().parents[2]

#: Files whose raise statements must all be RDAError subclasses (the vehicle-file and design
#: side of issue 13.5; the kernel redesign covers model, simulation, thrusters, control, analysis).
HARDENED = ["rda_core/vehicles/schema.py", "rda_core/vehicles/__init__.py", "rda_core/vehicles/scenarios.py",
            "rda_core/environment.py",
            *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "rda_core/design").glob("*.py"))]

PLAIN = re.compile(r"raise (ValueError|TypeError|KeyError|IndexError|RuntimeError|ArithmeticError|"
                   r"OverflowError|ZeroDivisionError|AttributeError|LookupError|Exception)\(")


def _public_exceptions(module):
    return [obj for name, obj in vars(module).items()
            if not name.startswith("_") and inspect.isclass(obj) and issubclass(obj, BaseException)
            and obj.__module__ == module.__name__]


def test_every_public_exception_type_in_errors_derives_from_rda_error():
    found = _public_exceptions(errors)
    assert {"RDAError", "VehicleFileError", "SimulationError", "ConfigurationError", "DesignError"} <= \
        {c.__name__ for c in found}
    for cls in found:
        assert issubclass(cls, RDAError), cls


@pytest.mark.parametrize("cls", [errors.VehicleFileError, errors.ConfigurationError, errors.DesignError])
def test_argument_errors_are_also_value_errors(cls):
    assert issubclass(cls, ValueError) and issubclass(cls, RDAError)


def test_design_exceptions_derive_from_rda_error():
    for cls in (rd.TetherSlackError, rd.TetherSolveError, rd.DesignError):
        assert issubclass(cls, RDAError)


@pytest.mark.parametrize("path", HARDENED)
def test_no_plain_builtin_raise_in_hardened_files(path):
    text = (ROOT / path).read_text()
    bad = [f"{path}:{i}: {line.strip()}" for i, line in enumerate(text.splitlines(), 1) if PLAIN.search(line)]
    assert not bad, "raise an RDAError subclass from rda_core.errors instead:\n" + "\n".join(bad)
