"""benches/RESULTS.md holds every benchmark's headline tables: the integration benchmark
writes the file itself, and the ray-tracing and render benchmarks (whose full reports are
RESULTS-raytracing.md and RESULTS-render.md) each keep one section of it, between
`<!-- section: NAME -->` and `<!-- end: NAME -->`. A benchmark rewrites only its own part.
"""

import os
import re

_SECTION = re.compile(r"<!-- section: (?P<name>[\w-]+) -->\n.*?<!-- end: (?P=name) -->\n", re.S)


def summary(report, keep, title, full_name):
    """The parts of a Markdown report worth quoting: its bullet list under the title and
    the `## ` sections whose heading starts with one of `keep`, headings one level down,
    under `## title`."""
    blocks = report.split("\n## ")
    head = [ln for ln in blocks[0].splitlines() if ln.startswith("- ")]
    out = [f"## {title}", "", f"From `benches/{full_name}` (the full report).", ""] + head + [""]
    for b in blocks[1:]:
        if any(b.startswith(k) for k in keep):
            out.append("### " + b.rstrip().replace("\n### ", "\n#### ") + "\n")
    return "\n".join(out).rstrip() + "\n"


def sections(text):
    """The benchmark sections kept in a RESULTS.md text, in order."""
    return [m.group(0) for m in _SECTION.finditer(text)]


def write_section(folder, name, body):
    """Put `body` as section `name` of folder/RESULTS.md (replacing the old one, else at
    the end); written to a temporary file, then renamed."""
    path = os.path.join(folder, "RESULTS.md")
    old = open(path, encoding="utf-8").read() if os.path.exists(path) else "# Benchmark results\n"
    block = f"<!-- section: {name} -->\n{body.rstrip()}\n<!-- end: {name} -->\n"
    if re.search(rf"<!-- section: {re.escape(name)} -->", old):
        new = _SECTION.sub(lambda m: block if m.group("name") == name else m.group(0), old)
    else:
        new = old.rstrip() + "\n\n" + block
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(new)
    os.replace(tmp, path)
