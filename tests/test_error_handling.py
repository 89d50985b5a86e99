"""No error is swallowed: every broad ``except`` in the package re-raises or tells the user what it caught."""

from __future__ import annotations

import ast

from test_layers import module_files

BROAD = {"Exception", "BaseException"}


def broad_handlers_that_hide_the_error(source: str) -> list[int]:
    """Line numbers of ``except Exception`` (or bare ``except``) handlers that neither raise nor use the error."""
    hidden = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.ExceptHandler):
            continue
        names = (
            {n.id for n in ast.walk(node.type) if isinstance(n, ast.Name)}
            if node.type is not None
            else {"BaseException"}
        )
        if not names & BROAD:
            continue
        raises = any(isinstance(n, ast.Raise) for n in ast.walk(node))
        uses = node.name is not None and any(isinstance(n, ast.Name) and n.id == node.name for n in ast.walk(node))
        if not (raises or uses):
            hidden.append(node.lineno)
    return hidden


def test_no_broad_except_in_the_package_swallows_the_error():
    hidden = [
        f"{module}:{line}"
        for module, path in module_files(include_perf=False).items()
        for line in broad_handlers_that_hide_the_error(path.read_text())
    ]
    assert hidden == []


def test_the_scan_finds_a_swallowed_error():
    assert broad_handlers_that_hide_the_error("try:\n    f()\nexcept Exception:\n    pass\n") == [3]
    assert broad_handlers_that_hide_the_error("try:\n    f()\nexcept:\n    x = 1\n") == [3]
    assert broad_handlers_that_hide_the_error("try:\n    f()\nexcept Exception as e:\n    log(e)\n") == []
    assert broad_handlers_that_hide_the_error("try:\n    f()\nexcept (OSError, Exception):\n    raise\n") == []
    assert broad_handlers_that_hide_the_error("try:\n    f()\nexcept ValueError:\n    pass\n") == []
