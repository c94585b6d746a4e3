"""Read a YAML file into plain Python values plus the line and column of every key path.

PyYAML's safe_load forgets where a value came from and silently keeps the last of two
duplicate keys; sweep files are checked strictly (like trajopt's task files), so errors must
name FILE:LINE:COLUMN and the key path, and duplicates are errors.
"""
import yaml


class SweepError(Exception):
    """A bad sweep file or option: one line, `FILE:LINE:COLUMN: KEY.PATH: MESSAGE` where known."""

    def __init__(self, message, file=None, mark=None, key=None):
        where = ""
        if file:
            where = str(file)
            if mark:
                where += f":{mark[0]}:{mark[1]}"
            where += ": "
        if key:
            where += f"{key}: "
        super().__init__(where + message)


def join_path(parent, key):
    return f"{parent}.{key}" if parent else str(key)


class MarkedDocument:
    """The values of one YAML document and the (line, column), 1-based, of each key path.

    A mapping entry's path points at its value; `key_marks` holds where the key itself is
    (for unknown-key errors)."""

    def __init__(self, file, text):
        self.file = file
        self.marks = {}
        self.key_marks = {}
        try:
            loader = yaml.SafeLoader(text)
            try:
                node = loader.get_single_node()
                if node is None:
                    raise SweepError("the file is empty", file)
                self._walk(node, "")
                self.value = loader.construct_document(node)
            finally:
                loader.dispose()
        except yaml.MarkedYAMLError as e:
            m = e.problem_mark or e.context_mark
            mark = (m.line + 1, m.column + 1) if m else None
            raise SweepError(f"invalid YAML: {e.problem or e.context}", file, mark) from None
        except yaml.YAMLError as e:
            raise SweepError(f"invalid YAML: {e}", file) from None

    def _walk(self, node, path):
        self.marks[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
        if isinstance(node, yaml.MappingNode):
            seen = set()
            for key_node, value_node in node.value:
                if not isinstance(key_node, yaml.ScalarNode):
                    raise SweepError("a mapping key must be a plain name", self.file,
                                     (key_node.start_mark.line + 1, key_node.start_mark.column + 1), path or None)
                key = key_node.value
                child = join_path(path, key)
                if key in seen:
                    raise SweepError(f"duplicate key '{key}'", self.file,
                                     (key_node.start_mark.line + 1, key_node.start_mark.column + 1), child)
                seen.add(key)
                self.key_marks[child] = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
                self._walk(value_node, child)
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                self._walk(item, join_path(path, i))

    def mark(self, path):
        """The position of the value at `path`, or of its nearest ancestor that has one."""
        while True:
            if path in self.marks:
                return self.marks[path]
            if "." not in path:
                return self.marks.get("")
            path = path.rsplit(".", 1)[0]

    def error(self, path, message, at_key=False):
        mark = self.key_marks.get(path) if at_key else None
        return SweepError(message, self.file, mark or self.mark(path), path or None)
