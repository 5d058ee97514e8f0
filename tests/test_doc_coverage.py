"""At least 60 % of iapf's public functions and classes carry a runnable example (a numpydoc
``Examples`` section with a doctest); ``tools/doc_coverage.py`` defines the measure."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import doc_coverage  # noqa: E402


def test_at_least_sixty_percent_of_the_public_api_has_an_example():
    share, done, missing = doc_coverage.coverage()
    assert share >= doc_coverage.THRESHOLD, (
        f"{share:.1%} of the public functions and classes have an example (at least 60 % "
        f"asked); without one: {', '.join(missing[:20])} ..."
    )


def test_the_measure_counts_each_public_object_once_where_it_is_defined():
    objects = doc_coverage.public_objects()
    assert "iapf.planners.plan" in objects  # iapf.plan, counted where it is defined
    assert "iapf.search.astar.astar" in objects
    assert "iapf.online.controllers.dwa.DWAParams" in objects
    assert len({id(o) for o in objects.values()}) == len(objects)
    for name, obj in objects.items():
        module = obj.__module__
        assert name.startswith(module + "."), name
        assert not any(part.startswith("_") for part in module.split(".")), name


def test_alias_modules_are_left_out():
    names = {m.__name__ for m in doc_coverage.public_modules()}
    assert "iapf.field.config" in names and "iapf.online.controllers.base" in names
    for m in doc_coverage.public_modules():
        assert not (m.__doc__ or "").lstrip().startswith("Kept for compatibility"), m.__name__


def test_an_example_is_a_doctest():
    def with_example():
        """Examples
        --------
        >>> 1 + 1
        2
        """

    def without():
        """Examples: none here."""

    assert doc_coverage.has_example(with_example) and not doc_coverage.has_example(without)
