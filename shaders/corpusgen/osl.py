"""A small OSL source builder for the corpus generator.

It only formats text: every family decides what the shader does. The output is
deterministic (no dict/set iteration order leaks into it) so that re-running the
generator with the same seed rewrites the same bytes.
"""

import math


def fnum(x):
    """A float literal that OSL reads as a float (never an int: 1/2 is 0 in OSL)."""
    if isinstance(x, int) and not isinstance(x, bool):
        x = float(x)
    if x == 0.0:
        return "0.0"
    if not math.isfinite(x):
        raise ValueError("non-finite literal")
    a = abs(x)
    if 1e-4 <= a < 1e6:
        s = ("%.4f" % x).rstrip("0")
        if s.endswith("."):
            s += "0"
        if s in ("0.0", "-0.0"):  # keep small values that %.4f would lose
            s = "%.4g" % x
    else:
        s = "%.4g" % x
    if "." not in s and "e" not in s:
        s += ".0"
    return s


def inum(x):
    return str(int(x))


def col(c):
    """color(r, g, b), or color(v) for a grey."""
    r, g, b = c
    if r == g == b:
        return "color(%s)" % fnum(r)
    return "color(%s, %s, %s)" % (fnum(r), fnum(g), fnum(b))


def vec(c, kind="vector"):
    return "%s(%s, %s, %s)" % (kind, fnum(c[0]), fnum(c[1]), fnum(c[2]))


def quote(s):
    return '"%s"' % s.replace("\\", "\\\\").replace('"', '\\"')


class Param:
    __slots__ = ("type", "name", "default", "meta", "output")

    def __init__(self, type_, name, default, meta, output):
        self.type = type_
        self.name = name
        self.default = default
        self.meta = meta
        self.output = output


# Two metadata spellings seen in production shaders: OSL's own (help/min/max) and
# the testsuite's (description/UImin/UImax). A shader uses one of them throughout.
META_STYLES = (
    {"help": "help", "min": "min", "max": "max"},
    {"help": "description", "min": "UImin", "max": "UImax"},
)


class Shader:
    """Accumulates the pieces of one shader and renders them as OSL text."""

    def __init__(self, name, kind, description, rng):
        self.name = name
        self.kind = kind
        self.description = description
        self.header = []  # comment lines, without the leading //
        self.decls = []  # top-level declarations (renderer builtin closures)
        self.functions = []  # user function definitions (text blocks)
        self._function_names = set()
        self.params = []
        self.body = []
        self._indent = 1
        self.meta_style = META_STYLES[rng.randrange(len(META_STYLES))]
        self.compact = rng.random() < 0.15  # parameters on few lines, no metadata
        self.output_closure = None

    # -- declarations ---------------------------------------------------------
    def param(self, type_, name, default, help_text=None, lo=None, hi=None, **extra):
        """Adds a shader parameter; returns its name for use in expressions."""
        meta = []
        if help_text:
            meta.append(("string", self.meta_style["help"], quote(help_text)))
        if lo is not None:
            meta.append(("float", self.meta_style["min"], fnum(lo)))
        if hi is not None:
            meta.append(("float", self.meta_style["max"], fnum(hi)))
        for key in sorted(extra):
            value = extra[key]
            if isinstance(value, str):
                meta.append(("string", key, quote(value)))
            elif isinstance(value, int):
                meta.append(("int", key, inum(value)))
            else:
                meta.append(("float", key, fnum(value)))
        self.params.append(Param(type_, name, default, meta, False))
        return name

    def fparam(self, name, value, help_text=None, lo=None, hi=None, **extra):
        return self.param("float", name, fnum(value), help_text, lo, hi, **extra)

    def cparam(self, name, value, help_text=None, **extra):
        return self.param("color", name, col(value), help_text, 0.0, 1.0, **extra)

    def iparam(self, name, value, help_text=None, widget=None):
        extra = {"widget": widget} if widget else {}
        return self.param("int", name, inum(value), help_text, **extra)

    def sparam(self, name, value, help_text=None):
        return self.param("string", name, quote(value), help_text)

    def output(self, name):
        """Makes the shader node-style: the result goes to `output closure color name`."""
        self.params.append(Param("closure color", name, "0", [], True))
        self.output_closure = name
        return name

    def declare_builtin(self, text):
        if text not in self.decls:
            self.decls.append(text)

    def function(self, name, text):
        """Adds a user function once (several snippets may ask for the same helper)."""
        if name not in self._function_names:
            self._function_names.add(name)
            self.functions.append(text.strip("\n"))

    # -- body -----------------------------------------------------------------
    def line(self, text=""):
        self.body.append(("    " * self._indent + text) if text else "")

    def lines(self, *texts):
        for t in texts:
            self.line(t)

    def comment(self, text):
        self.line("// " + text)

    def open(self, text):
        self.line(text)
        self.line("{")
        self._indent += 1

    def close(self, trailer=""):
        self._indent -= 1
        self.line("}" + trailer)

    def result(self, expr):
        """Assigns the material's closure to Ci or to the output parameter."""
        target = self.output_closure or "Ci"
        self.line("%s = %s;" % (target, expr))

    # -- text -----------------------------------------------------------------
    def _param_text(self, p, last):
        out = "output " if p.output else ""
        text = "    %s%s %s = %s" % (out, p.type, p.name, p.default)
        sep = "" if last else ","
        if p.meta and not self.compact:
            items = ", ".join("%s %s = %s" % m for m in p.meta)
            return [text, "        [[ %s ]]%s" % (items, sep)]
        return [text + sep]

    def render(self):
        out = ["// " + h if h else "//" for h in self.header]
        out.append("")
        if self.decls:
            out.extend(self.decls)
            out.append("")
        for f in self.functions:
            out.append(f)
            out.append("")
        out.append(self.kind)
        if self.compact:
            out.append(self.name)
        else:
            out.append("%s" % self.name)
            out.append("    [[ string %s = %s ]]" % (self.meta_style["help"], quote(self.description)))
        out.append("(")
        # Outputs go last, as in node-style (Cycles, MaterialX) shaders.
        params = [p for p in self.params if not p.output] + [p for p in self.params if p.output]
        for i, p in enumerate(params):
            out.extend(self._param_text(p, i == len(params) - 1))
        out.append("  )")
        out.append("{")
        out.extend(self.body)
        out.append("}")
        return "\n".join(out) + "\n"
