"""Every public function, class, method and property of ``montelux`` has a numpydoc-style
docstring that ``help()`` shows: a summary; for callables a Parameters section naming each
parameter of the signature, a Returns section and Examples; and the examples run.

The public API is ``montelux.__all__``, the public methods and properties of each class in
it, and the public functions of ``montelux.warp``.
"""

import dataclasses
import doctest
import importlib
import inspect
import pkgutil
import pydoc
import re
import types

import pytest

import montelux as ml

# ---------------------------------------------------------------------------------------
# what is public


def _members(cls):
    """(name, raw attribute, kind) of the public members a class defines itself."""
    out = []
    for name, raw in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(raw, (staticmethod, classmethod)):
            out.append((name, raw, "static"))
        elif isinstance(raw, property) or inspect.isgetsetdescriptor(raw) or inspect.ismemberdescriptor(raw):
            out.append((name, raw, "property"))
        elif callable(raw):
            out.append((name, raw, "method"))
        else:
            out.append((name, raw, "data"))
    return out


def _public():
    """(qualified name, object, kind, owner) for everything public; owner is the class of
    a member, else None."""
    items = []
    for name in ml.__all__:
        obj = getattr(ml, name)
        if isinstance(obj, types.ModuleType):
            items.append((f"montelux.{name}", obj, "module", None))
            for fname, f in sorted(vars(obj).items()):
                if not fname.startswith("_") and callable(f):
                    items.append((f"montelux.{name}.{fname}", f, "function", None))
        elif inspect.isclass(obj):
            items.append((f"montelux.{name}", obj, "class", None))
            for mname, raw, kind in _members(obj):
                items.append((f"montelux.{name}.{mname}", raw, kind, obj))
        else:
            items.append((f"montelux.{name}", obj, "function", None))
    return items


PUBLIC = _public()
BY_KIND = {
    k: [(q, o, c) for q, o, kind, c in PUBLIC if kind == k]
    for k in ("module", "function", "class", "method", "static", "property", "data")
}


def ids(items):
    return [q for q, *_ in items]


# ---------------------------------------------------------------------------------------
# numpydoc parsing


def own_doc(obj):
    """The object's own docstring, dedented ('' if none). Not inherited, and for a
    dataclass not the signature that ``dataclass`` writes when there is none."""
    raw = obj.__func__.__doc__ if isinstance(obj, (staticmethod, classmethod)) else obj.__doc__
    if not raw or not raw.strip():
        return ""
    doc = inspect.cleandoc(raw)
    if inspect.isclass(obj) and dataclasses.is_dataclass(obj) and doc.startswith(obj.__name__ + "("):
        return ""
    return doc


def sections(doc):
    """{title: [lines]} of the numpydoc sections (a title underlined with dashes); the
    text before the first one is under ''."""
    lines = doc.splitlines()
    out, title = {"": []}, ""
    i = 0
    while i < len(lines):
        line = lines[i]
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if line.strip() and re.fullmatch(r"-{3,}", nxt.strip()) and len(nxt.strip()) == len(line.strip()):
            title = line.strip()
            out[title] = []
            i += 2
            continue
        out[title].append(line)
        i += 1
    return out


def documented_names(lines):
    """The names a Parameters / Attributes section documents: its unindented lines
    ``name : type`` or ``a, b : type``."""
    names = set()
    for line in lines:
        if not line.strip() or line[0].isspace():
            continue
        head = line.split(" : ")[0]
        for part in head.split(","):
            names.add(part.strip().lstrip("*"))
    return names


def signature_params(obj, drop_self):
    """The named parameters of the signature (no *args / **kwargs); None if there is no
    signature to read."""
    target = obj.__func__ if isinstance(obj, (staticmethod, classmethod)) else obj
    try:
        sig = inspect.signature(target)
    except (TypeError, ValueError):
        return None
    params = [p for p in sig.parameters.values() if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    if drop_self and params and params[0].name in ("self", "cls"):
        params = params[1:]
    return [p.name for p in params]


def check_summary(qualname, doc):
    assert doc, f"{qualname} has no docstring"
    summary = doc.split("\n\n")[0].strip()
    assert summary and not re.fullmatch(r"-+", summary.splitlines()[-1]), f"{qualname}: no summary line"
    assert not re.match(r"\S+\(.*\)\n--\n", doc), f"{qualname}: the docstring starts with a hand-written signature"


def check_callable(qualname, obj, doc, drop_self, need_params=True):
    s = sections(doc)
    params = signature_params(obj, drop_self)
    if need_params and params is None:
        pytest.fail(f"{qualname}: inspect.signature cannot read its signature (no text signature)")
    if params:
        assert "Parameters" in s, f"{qualname}: no Parameters section (its parameters: {params})"
        missing = [p for p in params if p not in documented_names(s["Parameters"])]
        assert not missing, f"{qualname}: Parameters does not document {missing}"
    assert "Returns" in s, f"{qualname}: no Returns section"
    assert "Examples" in s and ">>>" in "\n".join(s["Examples"]), f"{qualname}: no Examples section with code"


# ---------------------------------------------------------------------------------------
# the checks


def test_the_walk_finds_the_api():
    names = set(ids(PUBLIC))
    for expected in [
        "montelux.integrate",
        "montelux.Scene",
        "montelux.Scene.intersect",
        "montelux.Estimate.ci",
        "montelux.Estimate.stderr",
        "montelux.warp",
        "montelux.warp.uniform_cone_pdf",
        "montelux.ConvergenceStudy.plot",
        "montelux.Render.save",
        "montelux.Analytic.power",
    ]:
        assert expected in names
    assert len(BY_KIND["function"]) >= 30 and len(BY_KIND["class"]) >= 16


@pytest.mark.parametrize("qualname,obj,owner", BY_KIND["function"], ids=ids(BY_KIND["function"]))
def test_functions(qualname, obj, owner):
    doc = own_doc(obj)
    check_summary(qualname, doc)
    check_callable(qualname, obj, doc, drop_self=False)


@pytest.mark.parametrize(
    "qualname,obj,owner", BY_KIND["method"] + BY_KIND["static"], ids=ids(BY_KIND["method"] + BY_KIND["static"])
)
def test_methods(qualname, obj, owner):
    doc = own_doc(obj)
    check_summary(qualname, doc)
    check_callable(qualname, obj, doc, drop_self=not isinstance(obj, (staticmethod, classmethod)))


@pytest.mark.parametrize("qualname,obj,owner", BY_KIND["property"], ids=ids(BY_KIND["property"]))
def test_properties(qualname, obj, owner):
    check_summary(qualname, own_doc(obj))


@pytest.mark.parametrize("qualname,cls,owner", BY_KIND["class"], ids=ids(BY_KIND["class"]))
def test_classes(qualname, cls, owner):
    doc = own_doc(cls)
    check_summary(qualname, doc)
    s = sections(doc)
    assert "Examples" in s and ">>>" in "\n".join(s["Examples"]), f"{qualname}: no Examples section with code"
    attributes = documented_names(s.get("Attributes", []))
    if dataclasses.is_dataclass(cls):
        fields = [f.name for f in dataclasses.fields(cls) if not f.name.startswith("_")]
        missing = [f for f in fields if f not in attributes]
        assert not missing, f"{qualname}: Attributes does not document the fields {missing}"
    else:
        params = signature_params(cls, drop_self=False) or []
        if params:
            assert "Parameters" in s, f"{qualname}: no Parameters section for the constructor's {params}"
            missing = [p for p in params if p not in documented_names(s["Parameters"])]
            assert not missing, f"{qualname}: Parameters does not document {missing}"
    data = [name for name, _, kind in _members(cls) if kind == "data"]
    missing = [d for d in data if d not in attributes]
    assert not missing, f"{qualname}: Attributes does not document the class attributes {missing}"


def test_warp_module():
    doc = own_doc(ml.warp)
    check_summary("montelux.warp", doc)
    assert "Examples" in sections(doc)


def test_help_shows_signature_and_sections():
    text = pydoc.render_doc(ml.integrate, renderer=pydoc.plaintext)
    assert "integrate(f, domain, n=100000, method='independent'" in text
    for part in ("Parameters", "target_rel_error : float", "Returns", "Raises", "Examples"):
        assert part in text
    text = pydoc.render_doc(ml.Scene, renderer=pydoc.plaintext)
    assert "intersect(self, /, origins, directions, t_max=None, fields=None)" in text
    assert "INTERSECT_FIELDS : list of str" in text


# ---------------------------------------------------------------------------------------
# the examples run


def _examples():
    seen, out = set(), []
    for qualname, obj, kind, _ in PUBLIC:
        if kind == "data":
            continue
        doc = own_doc(obj)
        if ">>>" in doc and doc not in seen:
            seen.add(doc)
            out.append((qualname, doc))
    return out


def _module_examples():
    """The docstrings of the package and of its pure-Python modules (their classes and
    functions are in the public walk already)."""
    out = []
    for info in pkgutil.iter_modules(ml.__path__):
        module = importlib.import_module(f"montelux.{info.name}")
        if not isinstance(getattr(module, "__file__", None), str) or not module.__file__.endswith(".py"):
            continue  # the compiled extension: its objects are walked through montelux
        if ">>>" in (module.__doc__ or ""):
            out.append((module.__name__, module.__doc__))
    if ">>>" in (ml.__doc__ or ""):
        out.append(("montelux", ml.__doc__))
    return out


EXAMPLES = _examples() + _module_examples()


@pytest.mark.parametrize("qualname,doc", EXAMPLES, ids=[q for q, _ in EXAMPLES])
def test_examples_run(qualname, doc, tmp_path, monkeypatch):
    if ".plot(" in doc:
        pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)  # examples may write files
    monkeypatch.setenv("MPLBACKEND", "Agg")
    test = doctest.DocTestParser().get_doctest(doc, {}, qualname, None, 0)
    flags = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
    runner = doctest.DocTestRunner(optionflags=flags)
    report = []
    runner.run(test, out=report.append)
    try:
        import matplotlib.pyplot as plt

        plt.close("all")
    except ImportError:
        pass
    assert runner.failures == 0, "".join(report)
