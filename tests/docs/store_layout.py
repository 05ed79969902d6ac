"""Every group, dataset and attribute of a forcescape store must be named in docs/store.md.

The doc's layout table ("## Layout") is read as a list of rows; a row's first column names
objects in backticks: a token starting with '/' is a full path, a bare name a sibling of
the previous path (`/diagrams/dimD/birth`, `death`); a column ending in "attrs" names the
objects whose attributes the row lists. An object of a store is documented when a row
names it (a group also when a documented path lies under it); an attribute when a row
that names its object has the attribute's name in backticks anywhere in the row.

Store names are matched through the doc's placeholders: dimD (a dimension), NAME (a
series, signal, aligned or predicted series), X__Y (a correlation pair), groupK (a
slip-size group), heatmap_dimD.

    store_layout.py DOC STORE.h5 [STORE.h5 ...]   # prints what is missing; exit 1 if any

Used by store_layout_test.py (ctest docs_store_layout) on the stores of a set of runs.
"""
import re
import sys

# Store path -> the doc's placeholder form. Order matters: the first match wins per segment.
NAME_PARENTS = ("/series", "/signals", "/inputs/signals", "/events/aligned", "/events/predict")


def pattern(path):
    if path == "/":
        return "/"
    parts = path.strip("/").split("/")
    out = []
    for i, seg in enumerate(parts):
        parent = "/" + "/".join(out)
        if re.fullmatch(r"dim\d+", seg):
            seg = "dimD"
        elif re.fullmatch(r"heatmap_dim\d+", seg):
            seg = "heatmap_dimD"
        elif re.fullmatch(r"group\d+", seg) and parent.startswith("/events/aligned/"):
            seg = "groupK"
        elif parent in NAME_PARENTS:
            seg = "NAME"
        elif parent == "/correlation":
            seg = "X__Y"
        out.append(seg)
    return "/" + "/".join(out)


def doc_rows(doc_text):
    """[(set of object patterns named, set of backticked tokens of the whole row)]."""
    rows = []
    in_layout = False
    for line in doc_text.splitlines():
        if line.startswith("## "):
            in_layout = line.strip() == "## Layout"
            continue
        if not in_layout or not line.startswith("| `"):
            continue
        cols = line.split(" | ")
        first = cols[0].lstrip("| ")
        names, base = set(), None
        for tok in re.findall(r"`([^`]+)`", first):
            if tok.startswith("/"):
                base = tok.rstrip("/") or "/"
                names.add(base)
            elif base is not None and re.fullmatch(r"[A-Za-z0-9_]+", tok):
                names.add(base.rsplit("/", 1)[0] + "/" + tok)
        tokens = set(re.findall(r"`([^`]+)`", line))
        rows.append((names, tokens))
    return rows


def walk(h5file):
    """{path: [attribute names]} over every object, the root included."""
    objs = {"/": list(h5file.attrs.keys())}

    def visit(name, obj):
        objs["/" + name] = list(obj.attrs.keys())

    h5file.visititems(visit)
    return objs


def missing(doc_text, stores):
    """Sorted list of 'object' or 'object attr NAME' the doc does not name, over the stores."""
    import h5py

    rows = doc_rows(doc_text)
    named = set().union(*(r[0] for r in rows)) if rows else set()
    out = set()
    for path in stores:
        with h5py.File(path, "r") as f:
            for obj, attrs in walk(f).items():
                p = pattern(obj)
                documented = p in named or p == "/" or any(n.startswith(p + "/") for n in named)
                if not documented:
                    out.add(p)
                for a in attrs:
                    if not any(p in r[0] and a in r[1] for r in rows):
                        out.add("%s attr %s" % (p, a))
    return sorted(out)


if __name__ == "__main__":
    text = open(sys.argv[1], encoding="utf-8").read()
    miss = missing(text, sys.argv[2:])
    for m in miss:
        print(m)
    sys.exit(1 if miss else 0)
