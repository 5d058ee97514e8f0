"""Convert the BARN challenge's 60 DynaBARN worlds into the package's data.

The DynaBARN worlds (A. Nair et al., "DynaBARN: Benchmarking Metric Ground Navigation in
Dynamic Environments", SSRR 2022) ship with the BARN challenge
(``jackal_helper/worlds/DynaBARN/world_N.world`` in the challenge's repository
``Daffan/the-barn-challenge``, MIT licence). The world files name each moving cylinder's
Gazebo model plugin (``<plugin filename='easylibobs_21.so'/>``); the motion is not in the
world file but compiled into that plugin (``jackal_helper/plugins/*.so``): its ``Load``
builds a looping ``gazebo::common::PoseAnimation(name, length, true)`` and adds key frames,
``CreateKeyFrame(t)`` then ``Translation(Vector3d(x, y, z))`` and ``Rotation(...)``. The
plugins' source is not published; the DynaBARN generator (github ``aninair1905/DynaBARN``,
``create_plugin_polynomial.py``) writes them in that one shape, compiled without
optimisation, so every constant is a literal that this script reads back: it disassembles
``Load`` with ``objdump`` (GNU binutils), follows the few instructions that move doubles
into the arguments of those calls, and reads each double from the plugin's ELF image.

Usage::

    python tools/dynabarn.py CHALLENGE_DIR [--out src/iapf/data/dynabarn]

``CHALLENGE_DIR`` is a checkout of the challenge's repository (it needs
``jackal_helper/worlds/DynaBARN``, ``jackal_helper/plugins`` and ``LICENSE``). It writes:

- ``worlds.csv``: ``world,obstacle,plugin,radius_m`` — the moving cylinders of each world;
- ``keyframes.csv``: ``plugin,length_s,loop,time_s,x,y`` — each plugin's animation (its
  length and loop flag repeated on each of its rows), in the order the plugin adds them;
- ``walls.csv``: ``world,name,xmin,ymin,xmax,ymax`` — the static boxes of each world;
- ``LICENSE``: the challenge's licence text, which covers the worlds and plugins.

Refuses (exit 2, one message) a world whose obstacle is not a cylinder of a plugin, a
plugin whose ``Load`` does not have the generator's shape, or a box that is turned.
"""

from __future__ import annotations

import argparse
import csv
import math
import re
import shutil
import struct
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

WORLDS = 60
_MODEL = re.compile(r"<model name=['\"]([^'\"]+)['\"]>(.*?)</model>", re.S)
_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


class ConversionError(Exception):
    """A world or plugin that this converter does not understand (exit 2)."""


@dataclass(frozen=True)
class KeyFrame:
    time: float
    x: float
    y: float
    z: float
    rotation: tuple[float, float, float]


@dataclass(frozen=True)
class Animation:
    length: float
    loop: bool
    frames: tuple[KeyFrame, ...]


# --- reading the plugins -------------------------------------------------------------------


def _sections(image: bytes) -> list[tuple[int, int, int]]:
    """``(address, file offset, size)`` of each section of an ELF64 little-endian image."""
    if image[:4] != b"\x7fELF" or image[4] != 2 or image[5] != 1:
        raise ConversionError("not an ELF64 little-endian shared object")
    shoff = struct.unpack_from("<Q", image, 0x28)[0]
    entsize, count = struct.unpack_from("<HH", image, 0x3A)
    out = []
    for i in range(count):
        addr, offset, size = struct.unpack_from("<QQQ", image, shoff + i * entsize + 0x10)
        if addr:
            out.append((addr, offset, size))
    return out


def _double(image: bytes, sections: list[tuple[int, int, int]], address: int) -> float:
    for addr, offset, size in sections:
        if addr <= address and address + 8 <= addr + size:
            return float(struct.unpack_from("<d", image, offset + address - addr)[0])
    raise ConversionError(f"no section holds address {address:#x}")


def _load_listing(path: Path) -> list[str]:
    """The disassembly (AT&T syntax, demangled) of the plugin's ``Load`` member."""
    res = subprocess.run(
        ["objdump", "-d", "-C", "--no-show-raw-insn", str(path)],
        capture_output=True,
        text=True,
        check=False,
    )
    if res.returncode != 0:
        raise ConversionError(f"{path}: objdump failed: {res.stderr.strip()[:200]}")
    lines, inside = [], False
    for line in res.stdout.splitlines():
        if re.match(r"^[0-9a-f]+ <gazebo::[A-Za-z0-9_]+::Load\(", line):
            inside = True
            continue
        if inside:
            if not line.strip():
                break
            lines.append(line)
    if not lines:
        raise ConversionError(f"{path}: no gazebo::*::Load member found")
    return lines


def read_plugin(path: Path) -> Animation:
    """The pose animation that plugin ``path`` builds in its ``Load``.

    A small interpreter of the instructions the generator's code compiles to at ``-O0``:
    doubles come from ``.rodata`` (``movsd ADDR(%rip),%xmmN`` or ``mov ADDR(%rip),%rax``),
    ``0.0`` from ``pxor``; they pass through stack slots, and the ``Vector3d`` and
    ``Quaternion`` constructors take the slots' addresses in ``rsi, rdx, rcx``.
    """
    image = path.read_bytes()
    sections = _sections(image)
    reg: dict[str, object] = {}
    slot: dict[int, float] = {}
    frames: list[KeyFrame] = []
    length, loop = math.nan, False
    time = math.nan
    vec: tuple[float, float, float] | None = None
    trans: tuple[float, float, float] | None = None
    rot: tuple[float, float, float] | None = None

    def flush() -> None:
        if math.isnan(time):
            return
        if trans is None or rot is None:
            raise ConversionError(f"{path}: a key frame without a translation and a rotation")
        frames.append(KeyFrame(time, *trans, rotation=rot))

    def stack(operand: str) -> int:
        m = re.fullmatch(r"(-?0x[0-9a-f]+)\(%rbp\)", operand)
        if not m:
            raise ConversionError(f"{path}: unexpected operand {operand!r}")
        return int(m.group(1), 16)

    def value(ptr: object) -> float:
        if not (isinstance(ptr, tuple) and ptr[0] == "slot" and ptr[1] in slot):
            raise ConversionError(f"{path}: a constructor argument that is not a known slot")
        return slot[ptr[1]]

    for line in _load_listing(path):
        parts = line.split("\t")
        if len(parts) < 2:
            continue
        text = parts[-1].strip()
        comment = ""
        if "#" in text:
            text, comment = (s.strip() for s in text.split("#", 1))
        op, _, args = text.partition(" ")
        ops = [a.strip() for a in args.strip().split(",")] if args.strip() else []
        if op == "call":
            name = args
            if "PoseAnimation::PoseAnimation(" in name:
                length = _float(reg.get("xmm0"), path, "the animation's length")
                loop = reg.get("edx") == 1
            elif "PoseAnimation::CreateKeyFrame(double)" in name:
                flush()
                time, trans, rot = _float(reg.get("xmm0"), path, "a key frame's time"), None, None
            elif "Vector3<double>::Vector3(double const&, double const&, double const&)" in name:
                vec = (value(reg.get("rsi")), value(reg.get("rdx")), value(reg.get("rcx")))
            elif "Quaternion<double>::Quaternion(double const&, double const&, double const&)" in (
                name
            ):
                vec = (value(reg.get("rsi")), value(reg.get("rdx")), value(reg.get("rcx")))
            elif "PoseKeyFrame::Translation(" in name:
                trans = vec
            elif "PoseKeyFrame::Rotation(" in name:
                rot = vec
            for r in ("rax", "xmm0", "rdx", "rsi", "rcx", "edx"):  # a call clobbers them
                reg.pop(r, None)
            continue
        if op in ("movsd", "mov", "movq") and len(ops) == 2:
            src, dst = ops
            if src.endswith("(%rip)"):
                m = re.match(r"([0-9a-f]+)", comment)
                if not m:
                    raise ConversionError(f"{path}: a rip-relative load without its address")
                reg[dst.lstrip("%")] = _double(image, sections, int(m.group(1), 16))
            elif src.startswith("%") and dst.endswith("(%rbp)"):
                v = reg.get(src.lstrip("%"))
                if isinstance(v, float):
                    slot[stack(dst)] = v
            elif src.endswith("(%rbp)") and dst.startswith("%"):
                reg[dst.lstrip("%")] = slot.get(stack(src), math.nan)
            elif src.startswith("$") and dst.startswith("%"):
                reg[dst.lstrip("%")] = int(src[1:], 16)
            elif src.startswith("%") and dst.startswith("%"):
                reg[dst.lstrip("%")] = reg.get(src.lstrip("%"))
            continue
        if op == "pxor" and len(ops) == 2 and ops[0] == ops[1]:
            reg[ops[1].lstrip("%")] = 0.0
            continue
        if op == "lea" and len(ops) == 2 and ops[0].endswith("(%rbp)"):
            reg[ops[1].lstrip("%")] = ("slot", stack(ops[0]))
            continue
    flush()
    if not frames or not math.isfinite(length) or length <= 0:
        raise ConversionError(f"{path}: found no pose animation with key frames and a length")
    return Animation(length, loop, tuple(frames))


def _float(v: object, path: Path, what: str) -> float:
    if not isinstance(v, float):
        raise ConversionError(f"{path}: could not follow {what}")
    return v


# --- reading the worlds -----------------------------------------------------------------


@dataclass(frozen=True)
class Wall:
    name: str
    box: tuple[float, float, float, float]


def read_world(path: Path) -> tuple[list[tuple[str, str, float]], list[Wall]]:
    """``(obstacles, walls)`` of a DynaBARN world file: ``(model, plugin, radius)`` of each
    animated cylinder, and each static box as ``xmin, ymin, xmax, ymax``.

    Read with regular expressions: the files are not well-formed XML (``<pose frame=>``).
    """
    text = path.read_text()
    obstacles, walls = [], []
    for name, body in _MODEL.findall(text):
        plugin = re.search(r"<plugin [^>]*filename=['\"]([^'\"]+)['\"]", body)
        cyl = re.search(rf"<cylinder>\s*<radius>\s*({_NUM})\s*</radius>", body)
        box = re.search(rf"<box>\s*<size>\s*({_NUM})\s+({_NUM})\s+({_NUM})\s*</size>", body)
        pose = re.search(rf"<pose[^>]*>\s*((?:{_NUM}\s+){{5}}{_NUM})\s*</pose>", body)
        if plugin:
            if not cyl:
                raise ConversionError(f"{path}: model {name!r} moves but is not a cylinder")
            obstacles.append((name, plugin.group(1), float(cyl.group(1))))
        elif box and pose:
            x, y, _z, roll, pitch, yaw = (float(v) for v in pose.group(1).split())
            if roll or pitch or yaw:
                raise ConversionError(f"{path}: box {name!r} is turned")
            sx, sy = float(box.group(1)), float(box.group(2))
            walls.append(Wall(name, (x - sx / 2, y - sy / 2, x + sx / 2, y + sy / 2)))
        else:
            raise ConversionError(f"{path}: model {name!r} is neither a plugin cylinder nor a box")
    if not obstacles:
        raise ConversionError(f"{path}: no moving obstacle")
    return obstacles, walls


# --- writing ----------------------------------------------------------------------------


def _g(v: float) -> str:
    return f"{v:.6g}" if v else "0"


def convert(source: Path, out: Path, worlds: int = WORLDS) -> dict[str, int]:
    """Read the challenge checkout ``source`` (its first ``worlds`` worlds) and write the data
    files into ``out``."""
    worlds_dir = source / "jackal_helper" / "worlds" / "DynaBARN"
    plugins_dir = source / "jackal_helper" / "plugins"
    licence = source / "LICENSE"
    for p in (worlds_dir, plugins_dir, licence):
        if not p.exists():
            raise ConversionError(f"{source}: no {p.relative_to(source)} (a challenge checkout?)")
    world_rows, wall_rows, used = [], [], {}
    for n in range(worlds):
        obstacles, walls = read_world(worlds_dir / f"world_{n}.world")
        for k, (_name, plugin, radius) in enumerate(obstacles):
            stem = plugin.removesuffix(".so")
            if stem not in used:
                used[stem] = read_plugin(plugins_dir / plugin)
            world_rows.append((n, k, stem, _g(radius)))
        wall_rows += [(n, w.name, *map(_g, w.box)) for w in walls]
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "worlds.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(("world", "obstacle", "plugin", "radius_m"))
        w.writerows(world_rows)
    frames = 0
    with open(out / "keyframes.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(("plugin", "length_s", "loop", "time_s", "x", "y"))
        for stem in sorted(used, key=_plugin_order):
            anim = used[stem]
            for k in anim.frames:
                if k.z or any(k.rotation):
                    raise ConversionError(f"{stem}: a key frame off the ground or turned")
                w.writerow((stem, _g(anim.length), int(anim.loop), _g(k.time), _g(k.x), _g(k.y)))
                frames += 1
    with open(out / "walls.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(("world", "name", "xmin", "ymin", "xmax", "ymax"))
        w.writerows(wall_rows)
    shutil.copyfile(licence, out / "LICENSE")
    return {"worlds": worlds, "obstacles": len(world_rows), "plugins": len(used), "frames": frames}


def _plugin_order(stem: str) -> tuple[str, int]:
    head, _, num = stem.rpartition("_")
    return head, int(num) if num.isdigit() else -1


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("source", type=Path, help="a checkout of Daffan/the-barn-challenge")
    parser.add_argument(
        "--out",
        type=Path,
        default=Path(__file__).resolve().parent.parent / "src" / "iapf" / "data" / "dynabarn",
    )
    args = parser.parse_args(argv)
    try:
        counts = convert(args.source, args.out)
    except (ConversionError, OSError) as exc:
        print(f"dynabarn: error: {exc}", file=sys.stderr)
        return 2
    print(", ".join(f"{v} {k}" for k, v in counts.items()), "->", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
