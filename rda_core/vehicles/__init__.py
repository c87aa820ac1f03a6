"""The vehicle library: built-in vehicles and users' TOML files.

>>> import rda_core as rda
>>> rda.vehicles.available()          # doctest: +SKIP
['rrc_rov2', ...]
>>> rov = rda.vehicles.load("rrc_rov2")
"""

from __future__ import annotations

import importlib
import inspect
import os
import stat
import tomllib
from importlib import resources
from pathlib import Path

import tomli_w

from rda_core.errors import VehicleFileError
from rda_core.vehicles.batch import VehicleBatch
from rda_core.vehicles.matrix import MatrixVehicle
from rda_core.vehicles.quaternion import QuaternionVehicle
from rda_core.vehicles.scenarios import default_scenario
from rda_core.vehicles.schema import MAX_FILE_BYTES, SCHEMA, SCHEMA_VERSION, VehicleParameters, is_real, parse

#: Built-in vehicles written as Python models (not matrix TOML files):
#: name -> "module:factory".  Read-only registry of the package's own models.
_PYTHON_VEHICLES = {"nps_auv": "rda_core.vehicles.nps_auv:NPSAUV", "dsrv": "rda_core.vehicles.dsrv:DSRV"}


def _data_dir():
    return resources.files("rda_core.vehicles") / "data"


def available():
    """Names of the built-in vehicles, sorted.

    Returns
    -------
    list of str
    """
    names = {p.name[:-5] for p in _data_dir().iterdir() if p.name.endswith(".toml")}
    return sorted(names | set(_PYTHON_VEHICLES))


def titles():
    """Display names of the built-in vehicles: ``{name: title}`` in :func:`available` order.

    Read from the files and the classes, without building the vehicles (building NPS AUV II
    solves its trim, which loads the compiled kernels).
    """
    out = {}
    for name in available():
        if name in _PYTHON_VEHICLES:
            module, factory = _PYTHON_VEHICLES[name].split(":")
            out[name] = getattr(getattr(importlib.import_module(module), factory), "name", name)
        else:
            out[name] = str(tomllib.loads((_data_dir() / f"{name}.toml").read_text(encoding="utf-8"))
                            .get("name", name))
    return out


def _size_text(n):
    return f"{n / (1 << 20):.1f} MiB" if n >= 1 << 20 else f"{n} bytes"


def loads(text: str | bytes, source: str = "<string>"):
    """Build a :class:`MatrixVehicle` from TOML text.

    Parameters
    ----------
    text : str or bytes
        The file's contents (bytes are decoded as UTF-8), at most
        :data:`~rda_core.vehicles.schema.MAX_FILE_BYTES` bytes.
    source : str
        Where the text came from (for messages).

    Raises
    ------
    VehicleFileError
        For text over the size limit, TOML syntax errors (with line and
        column), nesting beyond the limit, and invalid values (naming the key).
    """
    if isinstance(text, (bytes, bytearray)):
        if len(text) > MAX_FILE_BYTES:
            raise VehicleFileError("", f"{source}: larger than the {_size_text(MAX_FILE_BYTES)} a vehicle file may "
                                       f"have ({_size_text(len(text))}): is this a vehicle file?")
        try:
            text = bytes(text).decode("utf-8")
        except UnicodeDecodeError as exc:
            raise VehicleFileError("", f"{source}: not UTF-8 text ({exc.reason} at byte {exc.start}): "
                                       "save the file as UTF-8") from None
    if not isinstance(text, str):
        raise VehicleFileError("", f"{source}: vehicle file text must be str or bytes, got {type(text).__name__}")
    if len(text) > MAX_FILE_BYTES or len(text.encode("utf-8", "surrogatepass")) > MAX_FILE_BYTES:
        raise VehicleFileError("", f"{source}: larger than the {_size_text(MAX_FILE_BYTES)} a vehicle file may "
                                   "have: is this a vehicle file?")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise VehicleFileError("", f"{source}: not valid TOML: {exc}") from None
    except RecursionError:
        raise VehicleFileError("", f"{source}: arrays or inline tables nest too deeply to read (a vehicle file "
                                   "needs at most 5 levels): flatten the file") from None
    return MatrixVehicle(parse(data, source))


def read_limited(path, limit=MAX_FILE_BYTES):
    """Read at most ``limit`` bytes of a regular file.

    Opens without blocking (a FIFO cannot hang the caller), refuses
    anything that is not a regular file (``/dev/zero``, a FIFO, a
    directory) and reads at most ``limit + 1`` bytes, so an oversized file is
    refused without being read in full.

    Parameters
    ----------
    path : str or os.PathLike
    limit : int
        Largest accepted size [bytes].

    Returns
    -------
    bytes

    Raises
    ------
    VehicleFileError
        Unreadable, not a regular file, or larger than ``limit``.
    """
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except (OSError, ValueError, TypeError) as exc:
        raise VehicleFileError("", f"cannot read vehicle file {path}: {exc}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = ("a directory" if stat.S_ISDIR(mode) else "a FIFO" if stat.S_ISFIFO(mode)
                    else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "a special file")
            raise VehicleFileError("", f"cannot read vehicle file {path}: it is {kind}, not a regular file")
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(fd, min(1 << 16, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise VehicleFileError("", f"cannot read vehicle file {path}: {exc}") from None
    finally:
        os.close(fd)
    if size > limit:
        raise VehicleFileError("", f"vehicle file {path} is larger than the {_size_text(limit)} a vehicle file "
                                   "may have: is this a vehicle file?")
    return b"".join(chunks)


def _python_vehicle(key, options):
    module, factory = _PYTHON_VEHICLES[key].split(":")
    cls = getattr(importlib.import_module(module), factory)
    params = inspect.signature(cls).parameters
    for opt, value in options.items():
        if opt not in params:
            raise VehicleFileError(f"options.{opt}", f"{key} has no option {opt!r}; its options: "
                                                     f"{', '.join(params) or 'none'}")
        if value is not None and not is_real(value):
            raise VehicleFileError(f"options.{opt}", f"must be a number, got {type(value).__name__} {value!r}")
    try:
        return cls(**options)
    except VehicleFileError:
        raise
    except (ValueError, TypeError, ArithmeticError) as exc:
        raise VehicleFileError("options", f"{key}: {exc}") from None


def load(name_or_path: str | os.PathLike, **options):
    """Load a built-in vehicle by name or a vehicle TOML file by path.

    Parameters
    ----------
    name_or_path : str or os.PathLike
        A name from :func:`available` or the path of a ``.toml`` file (a
        regular file of at most
        :data:`~rda_core.vehicles.schema.MAX_FILE_BYTES` bytes).
    **options
        Passed to Python-coded vehicles (numbers, e.g. an actuator time
        constant [s]).

    Returns
    -------
    MatrixVehicle or another model of the protocol

    Raises
    ------
    VehicleFileError
        Unknown name or option, unreadable, special or oversized file, or
        invalid contents.
    """
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise VehicleFileError("", f"name_or_path must be a vehicle name or a path, got "
                                   f"{type(name_or_path).__name__} {name_or_path!r}")
    key = os.fspath(name_or_path) if isinstance(name_or_path, os.PathLike) else name_or_path
    if isinstance(key, bytes):
        key = os.fsdecode(key)
    if key in _PYTHON_VEHICLES:
        return _python_vehicle(key, options)
    if options:
        raise VehicleFileError("", f"matrix vehicles take no options, got {sorted(options)}")
    if "/" not in key and os.sep not in key and not key.endswith(".toml"):
        builtin = _data_dir() / f"{key}.toml"
        if not key or not builtin.is_file():
            raise VehicleFileError("", f"unknown vehicle {key!r}; available: {', '.join(available())}")
        return loads(builtin.read_text(encoding="utf-8"), source=key)
    return loads(read_limited(key), source=str(key))


def builtin_path(name):
    """Path of a built-in matrix vehicle's TOML file (to copy and edit)."""
    path = _data_dir() / f"{name}.toml"
    if not path.is_file():
        raise VehicleFileError("", f"{name!r} is not a built-in matrix vehicle file")
    return Path(str(path))


def dumps(vehicle):
    """TOML text of a matrix vehicle (its validated file contents; comments are not kept)."""
    return tomli_w.dumps(vehicle.params.data)


def with_thruster_model(vehicle, model: str, *, name: str | None = None, **options):
    """A matrix vehicle with every thruster on one thruster model (and controller), as its file would say.

    Parameters
    ----------
    vehicle : MatrixVehicle
    model : str
        One of :func:`rda_core.thrusters.available`.
    name : str, optional
        The new vehicle's name (default the vehicle's).
    **options
        ``parameters`` (the model's constants), ``parameter_set``, ``form``,
        ``controller``, ``controller_parameters``: the ``[thrusters]`` keys of
        :mod:`rda_core.thrusters.vehicle_file` (see its :func:`~rda_core.thrusters.vehicle_file.with_model`).

    Returns
    -------
    MatrixVehicle
        Validated like a loaded file; :func:`dumps` writes its file.

    Raises
    ------
    VehicleFileError
        Naming the key of a refused value.
    """
    from rda_core.thrusters.vehicle_file import with_model
    if not isinstance(vehicle, MatrixVehicle):
        raise VehicleFileError("", f"vehicle must be a matrix vehicle (a TOML file's), got {type(vehicle).__name__}")
    data = with_model(vehicle, model, **options)
    if name is not None:
        data["name"] = name
    return MatrixVehicle(parse(data, source=str(data.get("name", ""))))


def save(vehicle, path: str | os.PathLike) -> None:
    """Write a matrix vehicle to a TOML file that :func:`load` reads back identically."""
    Path(path).write_text(dumps(vehicle), encoding="utf-8")


__all__ = ["available", "titles", "load", "loads", "read_limited", "save", "dumps", "builtin_path", "MatrixVehicle",
           "with_thruster_model",
           "VehicleParameters", "VehicleBatch", "QuaternionVehicle", "SCHEMA", "SCHEMA_VERSION", "VehicleFileError",
           "default_scenario"]
