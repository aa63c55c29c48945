"""WGSL shaders: the shader folder, ``#include`` expansion with a line map for error
messages, and one compiled module per device and file."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from .hoststruct import generated


def shader_dir() -> Path:
    """Where the .wgsl files are: the checkout's top-level wgsl/, or the installed copy."""
    package = Path(__file__).resolve().parent.parent
    for candidate in (package.parent / "wgsl", package / "wgsl"):
        if (candidate / "sim" / "common.wgsl").is_file():
            return candidate
    raise FileNotFoundError(f"WGSL shader folder not found next to {package}")


_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')


class ShaderError(RuntimeError):
    """A WGSL file failed to compile; the message names the file and line."""


@dataclass
class ShaderSource:
    """A shader after include expansion, with a map from its lines to (file, line)."""

    name: str
    code: str
    line_map: list[tuple[str, int]]

    def locate(self, line: int) -> tuple[str, int]:
        """(file, line) of line ``line`` (1-based) of the expanded code."""
        if 1 <= line <= len(self.line_map):
            return self.line_map[line - 1]
        return (self.name, line)


def load_source(name: str, root: Path | None = None) -> ShaderSource:
    """Read ``name`` (relative to the shader folder) and expand ``#include "file"`` lines.

    Includes are relative to the shader folder and each file is included once (later includes
    of the same file are dropped), so shared structs are defined a single time. A name under
    ``gen/`` is WGSL generated from Python declarations (:mod:`.hoststruct`).
    """
    root = root or shader_dir()
    lines: list[str] = []
    line_map: list[tuple[str, int]] = []
    seen: set[str] = set()

    def expand(rel: str, stack: tuple[str, ...]) -> None:
        if rel in stack:
            raise ShaderError(f"{rel}: include cycle through {' -> '.join(stack)}")
        if rel in seen:
            return
        seen.add(rel)
        text = generated(rel) if rel.startswith("gen/") else None
        if text is not None:
            for number, line in enumerate(text.splitlines(), start=1):
                lines.append(line)
                line_map.append((rel, number))
            return
        path = root / rel
        if not path.is_file():
            where = f" (included from {stack[-1]})" if stack else ""
            raise ShaderError(f"{rel}: shader file not found{where}")
        for number, text in enumerate(path.read_text().splitlines(), start=1):
            match = _INCLUDE.match(text)
            if match:
                expand(match.group(1), (*stack, rel))
            else:
                lines.append(text)
                line_map.append((rel, number))

    expand(name, ())
    return ShaderSource(name, "\n".join(lines) + "\n", line_map)


_WGSL_POS = re.compile(r"wgsl:(\d+):(\d+)")


def rewrite_error(source: ShaderSource, message: str) -> str:
    def repl(match: re.Match) -> str:
        file, line = source.locate(int(match.group(1)))
        return f"{file}:{line}:{match.group(2)}"

    first = None
    match = _WGSL_POS.search(message)
    if match:
        file, line = source.locate(int(match.group(1)))
        first = f"{file}:{line}"
    body = _WGSL_POS.sub(repl, message)
    # naga prints the offending line numbers of the expanded source in its gutter; they are
    # left as they are, the header above names the real file and line.
    head = f"WGSL error in {first or source.name}"
    return f"{head}\n{body}"
