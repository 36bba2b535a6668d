"""Run a notebook's code cells top to bottom in one namespace, from the notebook's own
folder, with a non-interactive matplotlib backend (what `.ci/run` checks: the notebook
runs as written). Exit 1 with the cell number on the first failure."""

import json
import os
import pathlib
import sys
import traceback


def main(path: str) -> int:
    os.environ.setdefault("MPLBACKEND", "Agg")
    notebook = pathlib.Path(path).resolve()
    cells = [c for c in json.loads(notebook.read_text())["cells"] if c["cell_type"] == "code"]
    os.chdir(notebook.parent)
    namespace = {"__name__": "__main__"}
    for k, cell in enumerate(cells, 1):
        source = "".join(cell["source"])
        try:
            exec(compile(source, f"{notebook.name} cell {k}", "exec"), namespace)
        except Exception:
            traceback.print_exc()
            print(f"{notebook}: code cell {k} of {len(cells)} failed", file=sys.stderr)
            return 1
    print(f"{notebook.name}: {len(cells)} code cells ran")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
