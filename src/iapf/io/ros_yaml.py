"""The metadata of a ROS map: its YAML file read as Nav2's map_server reads it.

map_server (``nav2_map_server/src/map_io.cpp``, ``loadMapYaml``, ros-navigation/navigation2
at commit a3a97043ee93d92fe8d70ec56d183933169beb1c; the function is the same in the humble,
jazzy and kilted branches) reads its YAML with yaml-cpp, a YAML 1.2 library that keeps every
scalar as the text it was written as and converts it when asked:

* it asks for ``image`` (a string, not empty), ``resolution`` (a double), ``origin`` (a list of
  exactly three doubles), ``free_thresh`` and ``occupied_thresh`` (doubles), ``mode``
  (optional, a string compared case-insensitively with ``trinary``, ``scale`` and ``raw``;
  ``trinary`` when the key is absent) and ``negate`` (an int, else a bool), in this order; a
  missing key or a value that does not convert stops the load, naming the key;
* it looks at no other key: a map written by another tool often carries more
  (``map_type: occupancy`` in Nav2's own test maps); those are ignored, with one warning
  naming them;
* a double is the whole text read by a C++ stream (``0.1``, ``"0.1"``, ``1e-2``, ``+.5``,
  ``5.``) or ``.inf``, ``-.inf``, ``.nan`` in their three spellings; an int is read with its
  base from its prefix (``0x1f`` hexadecimal, ``017`` octal); a bool is ``true``, ``yes``,
  ``on``, ``y`` or their negations, in lower, upper or capitalised case. Quoting changes
  nothing: ``resolution: "0.05"`` is 0.05, ``negate: "1"`` is 1;
* ``negate`` is a C++ bool: every int but 0 is true (``negate: 2`` negates);
* a relative ``image`` is relative to the YAML file's folder; one that starts with ``/`` is
  absolute.

What iapf refuses beyond map_server, each with a message naming the file and the key: a key
given twice (yaml-cpp would take the first, most YAML readers the last), a ``resolution`` that
is not a finite number > 0 (no grid has one), an ``origin`` that is not finite or has a yaw
other than 0 (iapf's grids are not rotated), and thresholds that are not finite.
"""

from __future__ import annotations

import difflib
import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import yaml

from ..errors import IapfWarning, MapError, did_you_mean
from .reading import compose_yaml, not_a_regular_file

__all__ = ["RosMapMeta", "read_ros_meta", "MODES", "KEYS"]

MODES = ("trinary", "scale", "raw")
KEYS = ("image", "resolution", "origin", "free_thresh", "occupied_thresh", "mode", "negate")
"""The keys map_server reads, in the order it reads them; every one but ``mode`` is required."""

# std::istream >> double in the C locale: the whole text, trailing white space allowed
_DOUBLE = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?[ \t\r\n]*")
# std::istream >> int with no base set: 0x.. hexadecimal, 0.. octal, else decimal
_INT = re.compile(r"([-+]?)(?:0[xX]([0-9a-fA-F]+)|(0[0-7]*)|([1-9][0-9]*))[ \t\r\n]*")
_INF = (".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF")
_NEG_INF = ("-.inf", "-.Inf", "-.INF")
_NAN = (".nan", ".NaN", ".NAN")
_BOOLS = (("y", "n"), ("yes", "no"), ("true", "false"), ("on", "off"))
_NULLS = ("", "~", "null", "Null", "NULL")
_INT_MIN, _INT_MAX = -(2**31), 2**31 - 1


@dataclass(frozen=True)
class RosMapMeta:
    """The validated contents of a map YAML file."""

    image: Path
    resolution: float
    origin: tuple[float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str


# -- yaml-cpp's conversions (yaml-cpp/node/convert.h) --------------------------------------
def _scalar(node: yaml.Node) -> str | None:
    """The text of a scalar that is not null, as yaml-cpp's ``IsScalar`` sees it, else None."""
    if not isinstance(node, yaml.ScalarNode):
        return None
    if node.style is None and node.value in _NULLS and node.tag != "tag:yaml.org,2002:str":
        return None  # a plain empty, ~ or null is yaml-cpp's Null node, not a scalar
    return str(node.value)


def as_double(node: yaml.Node) -> float | None:
    """What yaml-cpp's ``node.as<double>()`` gives, or None where it throws.

    Examples
    --------
    >>> [as_double(yaml.compose(t)) for t in ('"0.1"', "1e-2", "+.5", ".NaN", "0x10", "1_0")]
    [0.1, 0.01, 0.5, nan, None, None]
    """
    text = _scalar(node)
    if text is None:
        return None
    if _DOUBLE.fullmatch(text):
        value = float(text)
        return value if math.isfinite(value) else None  # the stream fails on an overflow
    if text in _INF:
        return math.inf
    if text in _NEG_INF:
        return -math.inf
    return math.nan if text in _NAN else None


def as_int(node: yaml.Node) -> int | None:
    """What yaml-cpp's ``node.as<int>()`` gives, or None where it throws.

    Examples
    --------
    >>> [as_int(yaml.compose(t)) for t in ("1", '"0"', "0x1f", "017", "08", "1.0", "true")]
    [1, 0, 31, 15, None, None, None]
    """
    text = _scalar(node)
    match = _INT.fullmatch(text) if text is not None else None
    if match is None:
        return None
    sign, hexa, octal, decimal = match.groups()
    value = int(hexa, 16) if hexa else int(octal, 8) if octal else int(decimal)
    value = -value if sign == "-" else value
    return value if _INT_MIN <= value <= _INT_MAX else None


def as_bool(node: yaml.Node) -> bool | None:
    """What yaml-cpp's ``node.as<bool>()`` gives, or None where it throws.

    Examples
    --------
    >>> [as_bool(yaml.compose(t)) for t in ("true", "No", "ON", "y", "TRue", "1")]
    [True, False, True, True, None, None]
    """
    text = _scalar(node)
    if text is None or not _flexible_case(text):
        return None
    for true, false in _BOOLS:
        if text.lower() == true:
            return True
        if text.lower() == false:
            return False
    return None


def _flexible_case(text: str) -> bool:
    """yaml-cpp's ``IsFlexibleCase``: all lower case, or a capital then all lower or all upper."""

    def lower(s: str) -> bool:
        return all("a" <= c <= "z" for c in s)

    def upper(s: str) -> bool:
        return all("A" <= c <= "Z" for c in s)

    return lower(text) or (upper(text[:1]) and (lower(text[1:]) or upper(text[1:])))


def _shown(node: yaml.Node) -> str:
    if isinstance(node, yaml.ScalarNode):
        return repr(node.value)[:60]
    if isinstance(node, yaml.SequenceNode):
        n = len(node.value)
        return f"a list of {n} item{'s' * (n != 1)}"  # its length: the error is often there
    return "a mapping"


# -- the document ---------------------------------------------------------------------------
def _keys(path: Path, root: yaml.Node | None) -> dict[str, yaml.Node]:
    if not isinstance(root, yaml.MappingNode):
        got = "an empty file" if root is None else _shown(root)
        raise MapError(f"{path}: expected a mapping of keys (image, resolution, ...), got {got}")
    doc: dict[str, yaml.Node] = {}
    lines: dict[str, int] = {}
    for key_node, value in root.value:
        key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
        if not isinstance(key, str):
            continue  # a list or a mapping as a key: no key map_server asks for
        line = key_node.start_mark.line + 1
        if key in doc:
            raise MapError(f"{path}: key {key!r} given twice (lines {lines[key]} and {line})")
        doc[key], lines[key] = value, line
    return doc


def _missing(path: Path, doc: dict[str, yaml.Node], key: str) -> MapError:
    """A required key is absent: name it, and the key of the file it was likely meant to be."""
    others = [k for k in doc if k not in KEYS]
    close = difflib.get_close_matches(key, others, n=1)
    hint = f" (the file has {close[0]!r}: misspelt?)" if close else ""
    return MapError(f"{path}: missing required key {key!r}{hint}")


def _warn_ignored(path: Path, doc: dict[str, yaml.Node]) -> None:
    ignored = [k for k in doc if k not in KEYS]
    if ignored:
        # a misspelt required key has stopped the read already; a misspelt 'mode' has not
        named = ", ".join(f"{k!r}{did_you_mean(k, KEYS)}" for k in ignored)
        warnings.warn(
            f"{path}: ignoring keys map_server does not read: {named}",
            IapfWarning,
            stacklevel=4,
        )


def _number(path: Path, doc: dict[str, yaml.Node], key: str) -> float:
    """A required double, finite."""
    if key not in doc:
        raise _missing(path, doc, key)
    value = as_double(doc[key])
    if value is None:
        raise MapError(f"{path}: key {key!r} must be a number, got {_shown(doc[key])}")
    return _finite(path, key, value)


def _finite(path: Path, key: str, value: float) -> float:
    if not math.isfinite(value):
        raise MapError(f"{path}: key {key!r} must be finite, got {value}")
    return value


def _image(path: Path, doc: dict[str, yaml.Node]) -> Path:
    if "image" not in doc:
        raise _missing(path, doc, "image")
    text = _scalar(doc["image"])
    if text is None or not text.strip():
        got = _shown(doc["image"])
        raise MapError(f"{path}: key 'image' must be a non-empty file name, got {got}")
    image = Path(text) if text.startswith("/") else path.parent / text
    problem = not_a_regular_file(image)  # a directory, a FIFO, /dev/zero, a symlink loop ...
    if problem is not None:
        raise MapError(f"{path}: key 'image': image file {str(image)!r} {problem}")
    return image


def _origin(path: Path, doc: dict[str, yaml.Node]) -> tuple[float, float]:
    if "origin" not in doc:
        raise _missing(path, doc, "origin")
    node = doc["origin"]
    if not isinstance(node, yaml.SequenceNode) or len(node.value) != 3:
        raise MapError(f"{path}: key 'origin' must be a list [x, y, yaw], got {_shown(node)}")
    xyz = []
    for item in node.value:
        value = as_double(item)
        if value is None:
            raise MapError(f"{path}: key 'origin' must hold numbers, got {_shown(item)}")
        xyz.append(_finite(path, "origin", value))
    if xyz[2] != 0.0:
        raise MapError(
            f"{path}: key 'origin': rotated maps are not supported: "
            f"origin yaw = {xyz[2]} (expected 0)"
        )
    return (xyz[0], xyz[1])


def _mode(path: Path, doc: dict[str, yaml.Node]) -> str:
    if "mode" not in doc:
        return "trinary"
    text = _scalar(doc["mode"])
    mode = text.lower() if text is not None else None
    if mode not in MODES:
        hint = did_you_mean(mode, MODES) if mode is not None else ""
        raise MapError(
            f"{path}: key 'mode' must be one of {list(MODES)}, got {_shown(doc['mode'])}{hint}"
        )
    return mode


def _negate(path: Path, doc: dict[str, yaml.Node]) -> bool:
    if "negate" not in doc:
        raise _missing(path, doc, "negate")
    as_number = as_int(doc["negate"])
    if as_number is not None:
        return as_number != 0
    flag = as_bool(doc["negate"])
    if flag is None:
        raise MapError(
            f"{path}: key 'negate' must be an integer or true/false, got {_shown(doc['negate'])}"
        )
    return flag


def read_ros_meta(yaml_path: str | Path) -> RosMapMeta:
    """Read and check a map YAML file's keys, as map_server's ``loadMapYaml`` does.

    Examples
    --------
    >>> import tempfile, os
    >>> d = tempfile.mkdtemp()
    >>> _ = open(os.path.join(d, "m.pgm"), "wb").write(b"P5 1 1 255 " + bytes([0]))
    >>> _ = open(os.path.join(d, "m.yaml"), "w").write(
    ...     'image: m.pgm\\nresolution: "0.5"\\norigin: [-1, 2, 0]\\nnegate: true\\n'
    ...     "occupied_thresh: 0.65\\nfree_thresh: 0.196\\nmode: Scale\\n")
    >>> m = read_ros_meta(os.path.join(d, "m.yaml"))
    >>> m.resolution, m.origin, m.negate, m.mode
    (0.5, (-1.0, 2.0), True, 'scale')
    """
    path = Path(yaml_path)
    doc = _keys(path, compose_yaml(path, "map YAML", MapError))
    image = _image(path, doc)
    resolution = _number(path, doc, "resolution")
    if resolution <= 0:
        raise MapError(f"{path}: key 'resolution' must be > 0, got {resolution}")
    origin = _origin(path, doc)
    free = _number(path, doc, "free_thresh")
    occupied = _number(path, doc, "occupied_thresh")
    mode = _mode(path, doc)
    negate = _negate(path, doc)
    _warn_ignored(path, doc)  # once the file is known to be read: a refused one has its error
    return RosMapMeta(
        image=image,
        resolution=resolution,
        origin=origin,
        negate=negate,
        occupied_thresh=occupied,
        free_thresh=free,
        mode=mode,
    )
