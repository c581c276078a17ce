"""Reading YAML input files safely: UTF-8 text, no duplicate keys, no alias bombs; numbers as YAML 1.2 reads them.

Every problem is a ScenarioError naming the file, so the user sees one line.
"""

import math
import re
from collections.abc import Hashable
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
            if not isinstance(key, Hashable):  # the base class complains
                break
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r} at line {key_node.start_mark.line + 1}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


#: 5.0e6 and 1e-3 (YAML 1.1 wants a dot and a signed exponent)
_EXPONENT = re.compile(r"^[-+]?([0-9]+(\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$")
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _EXPONENT, list("-+0123456789."))
#: what a document nested deeper than the parser (or Python) takes is refused as
_DEEP = ("YAML nested at most a few hundred levels deep", "deeper nesting")


def _expanded_size(node, memo: dict) -> float:
    """Nodes ``node`` expands to, aliases counted at every use; ``memo`` ends with one entry per distinct node.

    Memoised, so a bomb is sized without being expanded (its size is just a big number).
    """
    if id(node) in memo:
        return memo[id(node)]
    memo[id(node)] = math.inf  # a node inside itself expands without end
    children = node.value if isinstance(node, yaml.SequenceNode) else [
        c for pair in node.value for c in pair] if isinstance(node, yaml.MappingNode) else []
    memo[id(node)] = 1 + sum(_expanded_size(c, memo) for c in children)
    return memo[id(node)]


def _text(path: Path) -> str:
    if not path.is_file():
        found = "no such file" if not path.exists() else "a folder" if path.is_dir() else "not a regular file"
        raise ScenarioError(path, "", "an existing YAML file", found)
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ScenarioError(path, "", f"a YAML file of at most {MAX_FILE_BYTES // 1_000_000} MB",
                                f"{size} bytes")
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
        memo: dict = {}
        if node is not None and _expanded_size(node, memo) > max(MAX_EXPANDED_NODES, ALIAS_GROWTH * len(memo)):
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
            raise ScenarioError(path, "", *_DEEP) from None
        found = f"a syntax error at {where}" + (f" ({problem})" if problem else "")
        raise ScenarioError(path, "", "valid YAML", found) from None
    except RecursionError:
        raise ScenarioError(path, "", *_DEEP) from None
    finally:
        if loader is not None:
            loader.dispose()
    if not isinstance(data, dict):
        raise ScenarioError(path, "", "a mapping of fields", type(data).__name__)
    return data
