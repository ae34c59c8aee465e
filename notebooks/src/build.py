"""Convert every notebooks/src/NN_*.py ("# %%" percent format) into notebooks/NN_*.ipynb.

Cells start at a line ``# %%`` (code) or ``# %% [markdown]`` (markdown; each line of
the cell body is a comment ``# text`` whose leading ``# `` is stripped). Text before the
first marker is ignored. Notebooks are written without outputs.

    python notebooks/src/build.py            # all sources
    python notebooks/src/build.py 03_water   # only sources whose name contains an argument
"""

import sys
from pathlib import Path

import nbformat

SRC = Path(__file__).resolve().parent
OUT = SRC.parent


def parse(text):
    """Return a list of (kind, source) cells from percent-format text."""
    cells, kind, lines = [], None, []
    for line in text.splitlines():
        if line.startswith("# %%"):
            if kind is not None:
                cells.append((kind, lines))
            kind = "markdown" if "[markdown]" in line else "code"
            lines = []
        elif kind is not None:
            lines.append(line)
    if kind is not None:
        cells.append((kind, lines))
    out = []
    for kind, body in cells:
        while body and not body[-1].strip():
            body.pop()
        while body and not body[0].strip():
            body.pop(0)
        if kind == "markdown":
            body = [ln[2:] if ln.startswith("# ") else ln.lstrip("#") for ln in body]
        out.append((kind, "\n".join(body)))
    return out


def build(src):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nb.metadata["language_info"] = {"name": "python"}
    for kind, source in parse(src.read_text()):
        make = nbformat.v4.new_markdown_cell if kind == "markdown" else nbformat.v4.new_code_cell
        nb.cells.append(make(source))
    # Stable cell ids so rebuilding an unchanged source gives an identical file.
    for i, cell in enumerate(nb.cells):
        cell["id"] = f"{src.stem[:40]}-{i}"
    nbformat.validate(nb)
    dest = OUT / (src.stem + ".ipynb")
    nbformat.write(nb, dest)
    return dest


def main(argv):
    sources = sorted(p for p in SRC.glob("[0-9][0-9]_*.py"))
    if argv:
        sources = [p for p in sources if any(a in p.name for a in argv)]
    for src in sources:
        print(build(src).relative_to(OUT.parent))


if __name__ == "__main__":
    main(sys.argv[1:])
