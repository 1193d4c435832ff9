import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))


def pytest_collection_modifyitems(items):
    """The tests marked `long` (a minute or more on a quiet machine) start first. pytest-xdist
    hands the work out in collection order, a unit (a test, or an xdist_group) to whichever
    worker is free; a long test taken near the end keeps one worker busy while the others
    have nothing left (the suite's tail), taken first the short tests fill in around it.
    The sort is stable: the long tests keep their order, and so do the others."""
    items.sort(key=lambda item: item.get_closest_marker("long") is None)
