"""Every docstring example of the package runs (doctest): the extension's functions and classes (their
docstrings are written in python/src/bind_*.cpp) and the pure-Python modules."""
import doctest
import inspect

import numpy as np
import pytest

import scanbound
import scanbound.units


def docstrings():
    seen = set()
    for modname, module in (("scanbound", scanbound), ("scanbound._scanbound", scanbound._scanbound),
                            ("scanbound.units", scanbound.units)):
        if module.__doc__:
            yield modname, module.__doc__
        for name, obj in vars(module).items():
            if name.startswith("__") or id(obj) in seen:
                continue
            seen.add(id(obj))
            if inspect.isclass(obj) or callable(obj):
                if getattr(obj, "__doc__", None):
                    yield f"{modname}.{name}", obj.__doc__
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    doc = getattr(member, "__doc__", None)
                    if doc and ">>>" in doc and not attr.startswith("__"):
                        yield f"{modname}.{name}.{attr}", doc


EXAMPLES = [(name, doc) for name, doc in docstrings() if ">>>" in doc]


def test_there_are_examples():
    assert len(EXAMPLES) >= 20


@pytest.mark.parametrize("name,doc", EXAMPLES, ids=[n for n, _ in EXAMPLES])
def test_docstring_example(name, doc):
    parser = doctest.DocTestParser()
    test = parser.get_doctest(doc, {"np": np, "scanbound": scanbound}, name, None, 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    out = []
    runner.run(test, out=out.append)
    assert runner.failures == 0, "".join(out)
