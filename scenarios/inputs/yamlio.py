"""Reading YAML input files safely: UTF-8 text, no duplicate keys, no alias bombs.

Every problem is a ScenarioError naming the file, so the user sees one line.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from ..errors import ScenarioError

#: largest number of nodes a document may expand to (aliases counted at every use)
MAX_EXPANDED_NODES = 100_000
#: largest input file accepted [bytes]
MAX_FILE_BYTES = 5_000_000


class _Loader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys in a mapping."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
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
        if node is not None and _expanded_size(node, {}, MAX_EXPANDED_NODES) > MAX_EXPANDED_NODES:
            raise ScenarioError(path, "", f"a document of at most {MAX_EXPANDED_NODES} values once aliases are "
                                "expanded", "aliases that expand past that (an alias bomb?)")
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
