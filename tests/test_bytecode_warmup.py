"""The bytecode written before xdist's workers start is what pytest itself reads (tests/bytecode_warmup.py)."""
from __future__ import annotations

import sys

import pytest
from _pytest.assertion.rewrite import PYC_TAIL, _read_pyc, get_cache_dir

from tests.bytecode_warmup import modules_to_warm, warm


def test_the_warm_up_writes_the_assert_rewritten_module_pytest_then_reads(tmp_path, pytestconfig, monkeypatch):
    monkeypatch.setattr(sys, "dont_write_bytecode", False)
    module = tmp_path / "test_sums.py"
    module.write_text("def test_sum():\n    total = 1 + 1\n    assert total == 3\n")
    assert warm(pytestconfig, [module]) == 1
    code = _read_pyc(module, get_cache_dir(module) / (module.name[:-3] + PYC_TAIL))
    assert code is not None
    space: dict = {}
    exec(code, space)
    with pytest.raises(AssertionError) as failed:
        space["test_sum"]()
    assert "assert 2 == 3" in str(failed.value)          # rewritten: the values are in the message
    assert warm(pytestconfig, [module]) == 0              # there already: nothing written again
    module.write_text("def test_sum():\n    assert 1 + 1 == 2\n")
    assert warm(pytestconfig, [module]) == 1              # the source changed: written again


def test_the_modules_warmed_are_the_tests_and_their_conftest_files(tmp_path):
    (tmp_path / "sub").mkdir()
    for name in ("conftest.py", "test_a.py", "helper.py", "sub/test_b.py", "sub/conftest.py", "sub/data.txt"):
        (tmp_path / name).write_text("")
    assert [p.relative_to(tmp_path).as_posix() for p in modules_to_warm([tmp_path])] == \
        ["conftest.py", "sub/conftest.py", "sub/test_b.py", "test_a.py"]
    assert [p.relative_to(tmp_path).as_posix() for p in modules_to_warm([f"{tmp_path}/sub/test_b.py::test_x"])] == \
        ["conftest.py", "sub/conftest.py", "sub/test_b.py"]
