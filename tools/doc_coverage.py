"""The share of iapf's public functions and classes whose docstring has a runnable example.

The public API, as measured here:

- the public modules: every module of the package whose dotted name has no part starting
  with ``_`` (``__init__`` stands for its package), less the ones kept only as aliases of
  another module (a docstring starting "Kept for compatibility");
- their public names: a module's ``__all__`` where it has one, else every name not starting
  with ``_``; of those, the functions and classes that the module itself defines or that
  ``__all__`` lists (each object counted once, where it is defined);
- an object has an example when its docstring holds a doctest (a ``>>>`` line), as a
  numpydoc ``Examples`` section does.

``python tools/doc_coverage.py`` prints the share and, with ``--missing``, the names
without an example; ``tests/test_doc_coverage.py`` keeps the share at 60 % or more.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import pkgutil
import sys
from types import ModuleType

import iapf

THRESHOLD = 0.60


def public_modules() -> list[ModuleType]:
    """Every public module of iapf, imported, in name order (aliases left out)."""
    names = ["iapf"]
    for info in pkgutil.walk_packages(iapf.__path__, "iapf."):
        if any(part.startswith("_") for part in info.name.split(".")):
            continue
        names.append(info.name)
    modules = []
    for name in sorted(names):
        module = importlib.import_module(name)
        if (module.__doc__ or "").lstrip().startswith("Kept for compatibility"):
            continue
        modules.append(module)
    return modules


def _is_api(obj: object) -> bool:
    return inspect.isfunction(obj) or inspect.isclass(obj)


def public_objects() -> dict[str, object]:
    """``{"module.name": object}`` of every public function and class, each once."""
    found: dict[int, tuple[str, object]] = {}
    for module in public_modules():
        listed = getattr(module, "__all__", None)
        names = list(listed) if listed is not None else [n for n in vars(module) if n[0] != "_"]
        for name in names:
            obj = getattr(module, name, None)
            if not _is_api(obj):
                continue
            defined_here = getattr(obj, "__module__", None) == module.__name__
            if listed is None and not defined_here:
                continue  # an import, not this module's own
            key = id(obj)
            home = f"{getattr(obj, '__module__', module.__name__)}.{obj.__qualname__}"  # type: ignore[union-attr]
            if key not in found:
                found[key] = (home, obj)
    return dict(sorted(found.values(), key=lambda kv: kv[0]))


def has_example(obj: object) -> bool:
    """True when the docstring of ``obj`` holds a doctest.

    Examples
    --------
    >>> has_example(has_example)
    True
    >>> has_example(public_modules)
    False
    """
    doc = inspect.getdoc(obj) or ""
    return ">>>" in doc


def coverage() -> tuple[float, list[str], list[str]]:
    """``(share, with_example, without)`` over :func:`public_objects`."""
    objects = public_objects()
    done = [name for name, obj in objects.items() if has_example(obj)]
    missing = [name for name, obj in objects.items() if not has_example(obj)]
    return len(done) / max(1, len(objects)), done, missing


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--missing", action="store_true", help="list the names without one")
    args = parser.parse_args(argv)
    share, done, missing = coverage()
    total = len(done) + len(missing)
    print(f"public functions and classes with an example: {len(done)} of {total} = {share:.1%}")
    if args.missing:
        print("\n".join(missing))
    return 0 if share >= THRESHOLD else 1


if __name__ == "__main__":
    sys.exit(main())
