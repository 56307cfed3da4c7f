"""Hostile text is data (issue 23, findings 1, 11, 12 and the fuzz test).

A data file's title, notes and names reach a Python module (``export --format py``), Markdown,
HTML, XML, JSON and ``.mat``; each is reproduced here and read back with an independent reader
(a fresh ``ast``/``runpy`` of the generated module, ``json``, ``scipy.io.loadmat``, ElementTree,
markdown-it-py, the standard library's HTML parser). Every test failed before its fix.
"""

from __future__ import annotations

import ast
import dataclasses
import html.parser
import json
import runpy
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from test_faults import _main, _one_line
from hardening_cases import _validation, _doc, _data_file, _set_title


# --- finding 1: code injection through `export --format py` ---------------------------------

def test_f01_a_title_cannot_run_code_from_the_exported_module(tmp_path, capsys):
    """``x\"\"\"; __import__("os").system("touch /tmp/PWNED"); y=\"\"\" \\`` as the title made
    ``runpy.run_path('inj.py')`` create the file; a backslash (``\\N``) broke the module."""
    canary = tmp_path / "PWNED"
    for title in (f'x"""; __import__("os").system("touch {canary}"); y=""" \\',
                  "RQ-4A \\N{BULLET} \\x \\u12 \\", "'''; import os; '''"):
        f = _data_file(tmp_path, "inj.toml", _set_title(title))
        out = tmp_path / "inj.py"
        proc = _main(capsys, "export", "--aircraft", f, "--format", "py", "--out", out)
        assert proc.returncode == 0, proc.stderr
        module = runpy.run_path(str(out))
        assert not canary.exists(), "the exported module ran code from the title"
        assert module["AIRCRAFT_TITLE"] == title
        assert module["__doc__"].startswith(f"Linear models of {title} (rq4a) at ")
        assert module["lateral"]().nstates == 5


# --- finding 11: report.md carried raw HTML and table-breaking pipes -------------------------

HOSTILE_MARKUP = "<script>alert(1)</script> | <img src=x onerror=alert(1)> **b** [l](javascript:x) `c`"


def _md_html(md: str) -> str:
    from markdown_it import MarkdownIt
    return MarkdownIt("commonmark").enable("table").render(md)


class _Tags(html.parser.HTMLParser):
    """The element structure of a page: (tag, attribute names) in order, text per tag, script bodies."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.tags, self.scripts, self.text = [], [], {}
        self._open = []
        self.rows = []        # cells per table row

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, tuple(sorted(a for a, _ in attrs))))
        self._open.append(tag)
        if tag == "tr":
            self.rows.append(0)
        if tag in ("td", "th") and self.rows:
            self.rows[-1] += 1
        if tag == "script":
            self.scripts.append("")

    def handle_endtag(self, tag):
        if tag in self._open:
            while self._open and self._open.pop() != tag:
                pass

    def handle_data(self, data):
        if self._open:
            self.text.setdefault(self._open[-1], []).append(data)
            if self._open[-1] == "script":
                self.scripts[-1] += data

    @classmethod
    def of(cls, page: str) -> "_Tags":
        p = cls()
        p.feed(page)
        p.close()
        return p


def test_f11_report_md_escapes_data_file_text(tmp_path):
    """report.md carried raw <script>, <img onerror> and '|' from the title and notes (the HTML
    page escaped them); a '|' broke its tables."""
    from rq4verify.compare.report.run_report import markdown_report
    from rq4verify.linear.aircraft_data import parse_aircraft

    def edit(d):
        d["aircraft"]["title"] = HOSTILE_MARKUP
        d["flying_qualities"]["class"]["note"] = HOSTILE_MARKUP
        d["derivatives"]["longitudinal"]["Cm_alpha"]["source"] = HOSTILE_MARKUP
    md = markdown_report(_validation(parse_aircraft(_doc(edit)), tmp_path), {})
    page = _Tags.of(_md_html(md))
    assert not page.scripts and not any(t == "img" for t, _ in page.tags)
    assert not any(a.startswith("on") for _, attrs in page.tags for a in attrs)
    assert "".join(page.text["h1"]) == f"rq4-verify validation report: {HOSTILE_MARKUP}"
    benign = _Tags.of(_md_html(markdown_report(_validation(parse_aircraft(_doc()), tmp_path), {})))
    assert page.tags == benign.tags            # the same tables, rows and cells
    assert page.rows == benign.rows


# --- finding 12: invisible and line-breaking characters passed the text rule -----------------

@pytest.mark.parametrize("char, name", [("\u2028", "a line separator"), ("\u2029", "a paragraph separator"),
                                        ("\u202e", "an invisible format character"),
                                        ("\u200b", "an invisible format character"),
                                        ("\ufeff", "an invisible format character")])
@pytest.mark.parametrize("where", ["aircraft.title", "flying_qualities.class"])
def test_f12_separators_and_format_characters_are_refused(tmp_path, capsys, char, name, where):
    """U+2028/U+2029, U+202E (bidi override), U+200B and U+FEFF passed the 'printable text on one
    line' rule (only category Cc was rejected) and reached the reports and the console."""
    if where == "aircraft.title":
        f = _data_file(tmp_path, "t.toml", _set_title(f"RQ-4A{char}Global Hawk"))
    else:
        f = _data_file(tmp_path, "t.toml",
                       lambda d: d["flying_qualities"]["class"].__setitem__("note", f"Class II{char}"))
    proc = _main(capsys, "linear", "--aircraft", f)
    _one_line(proc, "linear", f"field '{where}'", f"U+{ord(char):04X} ({name}", "categories Cc, Cf, Zl, Zp")


# --- the fuzz test: hostile text is data in every format -------------------------------------

#: Fragments that break a format when pasted raw: Python string and docstring ends, escapes,
#: Markdown and HTML markup, XML comment ends and entities, mathtext, format strings.
FRAGMENTS = ('"""', "'''", '"', "'", "\\", "\\N", "\\x", "\\u12", "{", "}", "{0}", "%s",
             '"; open(r"@CANARY@", "w"); "', '"""; open(r"@CANARY@", "w"); """',
             "<script>alert(1)</script>", "<img src=x onerror=alert(1)>", "|", "||", "**", "__", "`",
             "[x](javascript:alert(1))", "![i](x)", "# ", "- ", "> ", "&amp;", "&#x3c;", "<!--", "-->",
             "--", "-", "]]>", "<?xml?>", "$", "$\\frac{a}{$", "$x$", "~~", "\\|", "\u00e9", "\u03b6",
             "\u4e2d", "\U0001f6e9", "\u00a0")
#: Any character a text field may hold (the loader rejects Cc, Cf, Zl, Zp, U+FFFE, U+FFFF).
TEXT_CHARS = st.characters(exclude_categories=("Cc", "Cf", "Zl", "Zp", "Cs"), exclude_characters="\ufffe\uffff")
HOSTILE = st.lists(st.sampled_from(FRAGMENTS) | st.text(TEXT_CHARS, min_size=1, max_size=8),
                   min_size=1, max_size=8).map("".join)


@pytest.fixture(scope="module")
def fuzz_base(tmp_path_factory):
    """What the fuzz replaces the text of: a real sweep (2 points) and the benign outputs."""
    from rq4verify.compare.runs.source import AircraftSource
    from rq4verify.compare.runs.sweep import run_sweep

    tmp = tmp_path_factory.mktemp("fuzz")
    sweep = run_sweep(AircraftSource.load(None), [10000.0], [300.0, 320.0], tmp / "sweep")
    return {"sweep": sweep, "tmp": tmp}


def _outputs(aircraft, title: str, note: str, tmp: Path, base: dict) -> dict:
    """Every export and report format of ``aircraft`` (title ``title``, notes ``note``)."""
    from rq4verify.aircraft_xml.flight import jsbsim_directory_files
    from rq4verify._text import json_text
    from rq4verify.compare.report.batch_report import batch_html
    from rq4verify.compare.report.style import figure_bytes
    from rq4verify.compare.report.run_report import html_report, markdown_report
    from rq4verify.compare.report.sweep_plots import sweep_figures
    from rq4verify.compare.report.sweep_report import sweep_html
    from rq4verify.compare.runs.batch import BatchCase, BatchConfig, BatchResult, CaseResult
    from rq4verify.compare.flying.executor import ExecutorSpec
    from rq4verify.linear.export import build_export, render
    from rq4verify.linear.flight_condition import FlightCondition

    cond = FlightCondition.named(aircraft, "mission")
    export = build_export(aircraft, cond)
    result = _validation(aircraft, tmp)
    sweep = base["sweep"]
    source = dataclasses.replace(sweep.source, aircraft=aircraft, label=f"{note}/{title}.toml")
    sweep = dataclasses.replace(sweep, source=source)
    case = BatchCase(case_id="c", aircraft_label=f"{note}.toml", aircraft_sha256="0" * 64,
                     condition_name="mission", altitude_m=10000.0, speed_kt=320.0, input_set="modes",
                     stages=("audit",), amplitude_deg=None)
    batch = BatchResult(config=BatchConfig(path=f"{title}.toml", cases=(case,), aircraft={}),
                        results=(CaseResult(case=case, status="error", reason=note),),
                        executor=ExecutorSpec(), wall_time_s=1.0)
    return {"py": render(export, "py").decode("utf-8"), "json": render(export, "json").decode("utf-8"),
            "mat": render(export, "mat"), "xml": jsbsim_directory_files(aircraft, cond, 0.5),
            "md": markdown_report(result, {}), "html": html_report(result, {}),
            "sweep_html": sweep_html(sweep, {}), "batch_html": batch_html(batch, batch.to_pandas()),
            "sweep_json": json_text(sweep.to_dict()), "batch_json": json_text(batch.to_dict()),
            "figure": figure_bytes(sweep_figures(sweep)["trim_curves"]())}


def _py_shape(src: str):
    """The generated module's statements with every string constant blanked (its structure)."""
    tree = ast.parse(src)
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            node.value = ""
    return ast.dump(tree)


def _xml_shape(text: str):
    return [(el.tag if isinstance(el.tag, str) else "comment", tuple(sorted(el.attrib)))
            for el in ET.fromstring(text).iter()]


def _fuzz_aircraft(title: str, note: str):
    from rq4verify.linear.aircraft_data import parse_aircraft

    def edit(d):
        d["aircraft"]["title"] = title
        d["flying_qualities"]["class"]["note"] = note
        d["derivatives"]["longitudinal"]["Cm_alpha"]["source"] = note
    return parse_aircraft(_doc(edit))


@pytest.mark.slow   # > 4 s of CPU: the fast suite stays within 3 min on 2 cores
@pytest.mark.filterwarnings("ignore:Glyph .* missing from font")    # astral characters in titles
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(title=HOSTILE, note=HOSTILE)
def test_hostile_titles_and_notes_are_data_in_every_format(tmp_path, fuzz_base, title, note):
    """No code runs from any output and every output keeps the structure of a benign one."""
    import io

    from scipy.io import loadmat

    from rq4verify._text import mat_text, xml_text

    canary = tmp_path / "CANARY"
    title, note = (s.replace("@CANARY@", str(canary)).strip() or "t" for s in (title, note))
    got = _outputs(_fuzz_aircraft(title, note), title, note, tmp_path, fuzz_base)
    ref = fuzz_base.setdefault("benign", _outputs(_fuzz_aircraft("RQ-4A", "note"), "RQ-4A", "note",
                                                  tmp_path, fuzz_base))
    # .py: the same statements as the benign module (only string constants differ); importing it
    # runs no code of the title; the title and the docstring read back exactly
    assert _py_shape(got["py"]) == _py_shape(ref["py"])
    (tmp_path / "m.py").write_text(got["py"], encoding="utf-8")
    module = runpy.run_path(str(tmp_path / "m.py"))
    assert not canary.exists()
    assert module["AIRCRAFT_TITLE"] == title
    assert module["__doc__"].startswith(f"Linear models of {title} (rq4a) at ")
    # .json, .mat: the same fields, the title back exactly (MATLAB chars: one UTF-16 unit each)
    doc = json.loads(got["json"])
    assert doc["aircraft_title"] == title and doc.keys() == json.loads(ref["json"]).keys()
    assert json.loads(got["sweep_json"])["aircraft"]["label"] == f"{note}/{title}.toml"
    assert json.loads(got["batch_json"])["config"] == f"{title}.toml"
    assert json.loads(got["batch_json"])["cases"][0]["reason"] == note
    info = loadmat(io.BytesIO(got["mat"]))["info"][0, 0]
    assert str(info["aircraft_title"][0]) == mat_text(title)
    # JSBSim XML: every file parses to the benign file's elements; the title is text
    for rel, text in got["xml"].items():
        assert _xml_shape(text) == _xml_shape(ref["xml"][rel]), rel
    desc = ET.fromstring(got["xml"]["aircraft/rq4a/rq4a.xml"]).find("fileheader/description").text
    assert desc.startswith(xml_text(title) + ": ")
    # Markdown (rendered by markdown-it-py) and the HTML pages: the benign pages' elements, the
    # title as text, no script but the page's own sorting script
    for key, page in (("md", _md_html(got["md"])), ("html", got["html"]), ("sweep_html", got["sweep_html"]),
                      ("batch_html", got["batch_html"])):
        benign = _Tags.of(_md_html(ref["md"]) if key == "md" else ref[key])
        tags = _Tags.of(page)
        assert tags.tags == benign.tags and tags.rows == benign.rows, key
        assert tags.scripts == benign.scripts, key
    h1 = "".join(_Tags.of(_md_html(got["md"])).text["h1"])
    assert " ".join(h1.split()) == " ".join(f"rq4-verify validation report: {title}".split())
    assert "".join(_Tags.of(got["html"]).text["title"]) == f"rq4-verify: {title}"
    # the figure: drawn (no mathtext parsed from '$'), the title as SVG text
    svg = ET.fromstring(got["figure"])
    texts = ["".join(t.itertext()) for t in svg.iter("{http://www.w3.org/2000/svg}text")]
    assert any(t.startswith(title.split("$")[0][:20].strip()) for t in texts)
    assert not canary.exists()
