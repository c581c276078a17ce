"""Reading YAML input files safely: UTF-8 text, no duplicate keys, no alias bombs; numbers as YAML 1.2 reads them.

Every problem is a ScenarioError naming the file, so the user sees one line.
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from ..errors import ScenarioError

#: a document may always expand to this many nodes; beyond, aliases may at most multiply its own nodes by
#: ALIAS_GROWTH (a big file without aliases loads, a few lines of nested aliases do not)
MAX_EXPANDED_NODES = 100_000
ALIAS_GROWTH = 10
#: largest input file accepted [bytes]: a line of 20,000 sections written one per line takes about 4 MB
MAX_FILE_BYTES = 10_000_000


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """SafeLoader (libyaml's parser where installed: big files parse ten times faster) that refuses duplicate keys
    in a mapping and reads 5.0e6 as a number (YAML 1.2; 1.1 says text)."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":  # '<<: *block' merges; its keys may be overridden here
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:  # an unhashable key: let the base class complain
                break
            if duplicate:
                line = key_node.start_mark.line + 1
                raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r} at line {line}",
                                                        key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


_Loader.add_implicit_resolver("tag:yaml.org,2002:float", re.compile(r"^[-+]?([0-9]+(\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
                              list("-+0123456789."))


def _distinct_nodes(node, seen: set) -> int:
    """Number of distinct nodes of the composed document (each alias target once)."""
    stack = [node]
    while stack:
        n = stack.pop()
        if id(n) in seen:
            continue
        seen.add(id(n))
        if isinstance(n, yaml.SequenceNode):
            stack.extend(n.value)
        elif isinstance(n, yaml.MappingNode):
            stack.extend(c for pair in n.value for c in pair)
    return len(seen)


def _expanded_size(node, memo: dict, limit: int) -> int:
    """Number of nodes ``node`` expands to, aliases counted at every use (memoised: bombs stay cheap)."""
    found = memo.get(id(node))
    if found is not None:
        return found
    memo[id(node)] = limit + 1  # a cycle counts as too big
    size = 1
    if isinstance(node, yaml.SequenceNode):
        children = node.value
    elif isinstance(node, yaml.MappingNode):
        children = [n for pair in node.value for n in pair]
    else:
        children = []
    for child in children:
        size += _expanded_size(child, memo, limit)
        if size > limit:
            break
    memo[id(node)] = size
    return size


def _text(path: Path) -> str:
    if not path.is_file():
        found = "no such file" if not path.exists() else "a folder" if path.is_dir() else "not a regular file"
        raise ScenarioError(path, "", "an existing YAML file", found)
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ScenarioError(path, "", f"a YAML file of at most {MAX_FILE_BYTES // 1_000_000} MB", f"{size} bytes")
        data = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(path, "", "a readable file", exc.strerror or str(exc)) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(path, "", "UTF-8 text", f"bytes that are not UTF-8 (at byte {exc.start})") from None


def read_yaml(path: Path) -> dict:
    """The top-level mapping of a YAML file."""
    path = Path(path)
    text = _text(path)
    loader = None
    try:
        loader = _Loader(text)
        node = loader.get_single_node()
        limit = 0 if node is None else max(MAX_EXPANDED_NODES, ALIAS_GROWTH * _distinct_nodes(node, set()))
        if node is not None and _expanded_size(node, {}, limit) > limit:
            raise ScenarioError(path, "", f"a document whose aliases expand it at most {ALIAS_GROWTH}-fold (or to "
                                f"{MAX_EXPANDED_NODES} values)", "aliases that expand past that (an alias bomb?)")
        data = loader.construct_document(node) if node is not None else None
    except yaml.reader.ReaderError as exc:
        raise ScenarioError(path, "", "YAML text (printable characters)", f"character #x{exc.character:04x} at "
                            f"character {exc.position + 1}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else "the file"
        problem = getattr(exc, "problem", None) or ""
        if problem.startswith("duplicate key"):
            raise ScenarioError(path, "", "each key once in a mapping", problem) from None
        if "nesting depth" in problem:  # libyaml's own limit
            raise ScenarioError(path, "", "YAML nested at most a few hundred levels deep", "deeper nesting") from None
        raise ScenarioError(path, "", "valid YAML", f"a syntax error at {where}" + (f" ({problem})" if problem else "")
                            ) from None
    except RecursionError:
        raise ScenarioError(path, "", "YAML nested at most a few hundred levels deep", "deeper nesting") from None
    finally:
        if loader is not None:
            loader.dispose()
    if not isinstance(data, dict):
        raise ScenarioError(path, "", "a mapping of fields", type(data).__name__)
    return data
