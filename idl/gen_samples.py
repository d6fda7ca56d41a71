#!/usr/bin/env python3
"""Generates the transport facade's sample structs and both vendors' conversions from the IDL.

    gen_samples.py --idl idl/scole.idl --out-dir BUILD/gen

writes, under OUT_DIR/idl/ (included as "idl/samples.hpp"):
  samples.hpp         the mirror structs in namespace scole::dds (IDL `Foo` -> `FooSample`, an
                      IDL name already ending in `Sample` -> `...SampleData`), key_of() per
                      type and the X-macro list SCOLE_DDS_SAMPLE_TYPES
  cyclone_traits.hpp  scole::dds::cyclone::Traits<T>: Wire type, descriptor, to_wire (lends the
                      sample's storage), from_wire (copies)
  fastdds_traits.hpp  scole::dds::fastdds::Traits<T>: Wire and PubSub types, copies both ways

The IDL subset understood is the one idl/scole.idl uses: modules, `@final` structs, `@key` and
`@default(N)` members, the primitive types below, `string`, `sequence<double|long|long long|
string>` and comments. Anything else is an error `FILE:LINE: unsupported ...` (exit status 1),
so a construct the bindings would silently get wrong fails the build instead.

Python 3 standard library only.
"""

import argparse
import os
import re
import sys

# IDL primitive -> (C++ type of the mirror, default value of the mirror)
PRIMITIVES = {
    "boolean": ("bool", "false"),
    "octet": ("std::uint8_t", "0"),
    "short": ("std::int16_t", "0"),
    "unsigned short": ("std::uint16_t", "0"),
    "long": ("std::int32_t", "0"),
    "unsigned long": ("std::uint32_t", "0"),
    "long long": ("std::int64_t", "0"),
    "unsigned long long": ("std::uint64_t", "0"),
    "float": ("float", "0"),
    "double": ("double", "0"),
}
# sequence element -> (C++ element type, Cyclone sequence struct)
SEQUENCE_ELEMENTS = {
    "double": ("double", "dds_sequence_double"),
    "long": ("std::int32_t", "dds_sequence_long"),
    "long long": ("std::int64_t", "dds_sequence_long_long"),
    "string": ("std::string", "dds_sequence_string"),
}
STRUCT_ANNOTATIONS = {"final"}
MEMBER_ANNOTATIONS = {"key", "default"}

TOKEN = re.compile(
    r"(?P<ws>[ \t\r\n]+)|(?P<comment>//[^\n]*)|(?P<block>/\*.*?\*/)"
    r"|(?P<number>-?[0-9]+(?:\.[0-9]+)?)|(?P<ident>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<punct>[{}<>;:,()@\[\]])",
    re.S,
)


class IdlError(Exception):
    def __init__(self, line, message):
        super().__init__(message)
        self.line = line
        self.message = message


class Member:
    def __init__(self, line, idl_name, kind, elem, key, default, comment, doc):
        self.line = line
        self.idl_name = idl_name
        # IDL 4.2, 7.2.3.1: a leading underscore escapes a keyword and is not part of the name.
        self.name = idl_name[1:] if idl_name.startswith("_") else idl_name
        self.kind = kind  # "primitive", "string" or "sequence"
        self.elem = elem  # the primitive or sequence element type
        self.key = key
        self.default = default
        self.comment = comment
        self.doc = doc


class Struct:
    def __init__(self, line, module, name, doc):
        self.line = line
        self.module = module
        self.name = name
        self.doc = doc
        self.members = []

    @property
    def mirror(self):
        return self.name + ("Data" if self.name.endswith("Sample") else "Sample")


class Parser:
    def __init__(self, text):
        self.tokens = []
        self.comments = {}  # line -> comment text (without //), for // comments only
        line = 1
        pos = 0
        while pos < len(text):
            m = TOKEN.match(text, pos)
            if m is None:
                raise IdlError(line, "unsupported character %r" % text[pos])
            kind = m.lastgroup
            value = m.group()
            if kind == "comment":
                self.comments[line] = value[2:].strip()
            elif kind not in ("ws", "block"):
                self.tokens.append((kind, value, line))
            line += value.count("\n")
            pos = m.end()
        self.tokens.append(("eof", "", line))
        self.i = 0
        self.code_lines = {t[2] for t in self.tokens}

    def peek(self, ahead=0):
        return self.tokens[min(self.i + ahead, len(self.tokens) - 1)]

    def next(self):
        tok = self.peek()
        self.i += 1
        return tok

    def expect(self, value, what):
        kind, text, line = self.next()
        if text != value:
            raise IdlError(line, "unsupported %s: expected '%s', got '%s'" % (what, value, text or "end of file"))
        return line

    def ident(self, what):
        kind, text, line = self.next()
        if kind != "ident":
            raise IdlError(line, "unsupported %s '%s'" % (what, text or "end of file"))
        return text, line

    def doc_before(self, line):
        """The // comment lines directly above `line` (no code or blank line between)."""
        doc = []
        n = line - 1
        while n in self.comments and n not in self.code_lines:
            doc.insert(0, self.comments[n])
            n -= 1
        return doc

    def trailing(self, line):
        return self.comments.get(line, "") if line in self.code_lines else ""

    def annotations(self):
        found = []
        while self.peek()[1] == "@":
            self.next()
            name, line = self.ident("annotation")
            args = []
            if self.peek()[1] == "(":
                self.next()
                while self.peek()[1] != ")":
                    kind, text, tline = self.next()
                    if kind == "eof":
                        raise IdlError(tline, "unsupported annotation @%s: unterminated" % name)
                    args.append(text)
                self.next()
            found.append((name, args, line))
        return found

    def parse(self):
        structs = []
        while self.peek()[0] != "eof":
            kind, text, line = self.peek()
            if text != "module":
                raise IdlError(line, "unsupported top-level construct '%s' (only modules)" % text)
            self.next()
            module, _ = self.ident("module name")
            self.expect("{", "module")
            while self.peek()[1] != "}":
                structs.append(self.struct(module))
            self.next()
            self.expect(";", "module end")
        return structs

    def struct(self, module):
        first_line = self.peek()[2]
        annotations = self.annotations()
        kind, text, line = self.next()
        if text != "struct":
            raise IdlError(line, "unsupported construct '%s' (only @final structs)" % text)
        names = [a[0] for a in annotations]
        for name, args, aline in annotations:
            if name not in STRUCT_ANNOTATIONS or args:
                raise IdlError(aline, "unsupported struct annotation @%s" % name)
        if "final" not in names:
            raise IdlError(line, "unsupported struct without @final")
        name, _ = self.ident("struct name")
        s = Struct(line, module, name, self.doc_before(first_line))
        self.expect("{", "struct " + name)
        while self.peek()[1] != "}":
            s.members.append(self.member(s))
        self.next()
        self.expect(";", "struct end")
        if not s.members:
            raise IdlError(line, "unsupported empty struct %s" % name)
        if not any(m.key for m in s.members):
            raise IdlError(line, "unsupported struct %s without @key member" % name)
        return s

    def type_name(self):
        kind, text, line = self.next()
        if text == "unsigned":
            kind2, text2, _ = self.next()
            text = "unsigned " + text2
            if text2 == "long" and self.peek()[1] == "long":
                self.next()
                text += " long"
        elif text == "long" and self.peek()[1] == "long":
            self.next()
            text = "long long"
        return text, line

    def member(self, s):
        first_line = self.peek()[2]
        annotations = self.annotations()
        type_text, line = self.type_name()
        elem = None
        if type_text == "sequence":
            self.expect("<", "sequence")
            elem, eline = self.type_name()
            if elem not in SEQUENCE_ELEMENTS:
                raise IdlError(eline, "unsupported sequence element type '%s'" % elem)
            if self.peek()[1] == ",":
                raise IdlError(eline, "unsupported bounded sequence")
            self.expect(">", "sequence")
            kind = "sequence"
        elif type_text == "string":
            if self.peek()[1] == "<":
                raise IdlError(line, "unsupported bounded string")
            kind = "string"
        elif type_text in PRIMITIVES:
            kind = "primitive"
            elem = type_text
        else:
            raise IdlError(line, "unsupported member type '%s' in struct %s" % (type_text, s.name))
        name, nline = self.ident("member name")
        if self.peek()[1] == "[":
            raise IdlError(nline, "unsupported array member %s" % name)
        end = self.expect(";", "member %s (one declarator per member)" % name)
        key = False
        default = None
        for aname, args, aline in annotations:
            if aname not in MEMBER_ANNOTATIONS:
                raise IdlError(aline, "unsupported member annotation @%s" % aname)
            if aname == "key":
                if args or kind == "sequence":
                    raise IdlError(aline, "unsupported @key on %s" % name)
                key = True
            else:
                if kind != "primitive" or len(args) != 1:
                    raise IdlError(aline, "unsupported @default on %s" % name)
                default = args[0]
        if any(m.name == name.lstrip("_") for m in s.members):
            raise IdlError(nline, "unsupported duplicate member %s" % name)
        doc = self.doc_before(first_line)
        return Member(line, name, kind, elem, key, default, self.trailing(end), doc)


def cpp_type(m):
    if m.kind == "primitive":
        return PRIMITIVES[m.elem][0]
    if m.kind == "string":
        return "std::string"
    return "std::vector<%s>" % SEQUENCE_ELEMENTS[m.elem][0]


def banner(idl_name, what):
    return [
        "// Generated by idl/gen_samples.py from idl/%s: %s." % (idl_name, what),
        "// Do not edit; edit the IDL (or the generator) and rebuild.",
        "#pragma once",
        "",
    ]


def comment_lines(doc, indent):
    return ["%s// %s" % (indent, d) if d else indent + "//" for d in doc]


def gen_samples(structs, idl_name):
    out = banner(idl_name, "the facade's sample structs (units in the IDL)")
    out += ["#include <cstdint>", "#include <string>", "#include <tuple>", "#include <vector>", "", "namespace scole::dds {", ""]
    for s in structs:
        out += comment_lines(s.doc, "")
        out.append("// Mirror of %s::%s." % (s.module, s.name))
        out.append("struct %s {" % s.mirror)
        for m in s.members:
            out += comment_lines(m.doc, "  ")
            decl = "  %s %s" % (cpp_type(m), m.name)
            if m.kind == "primitive":
                decl += " = %s" % (m.default if m.default is not None else PRIMITIVES[m.elem][1])
            decl += ";"
            note = "; ".join(x for x in ("key" if m.key else "", m.comment) if x)
            out.append(decl + ("  // " + note if note else ""))
        out.append("};")
        out.append("")
    out.append("// The instance key of a sample: its @key members in IDL order, joined by '\\x1f'.")
    for s in structs:
        parts = []
        for m in s.members:
            if m.key:
                parts.append("s." + m.name if m.kind == "string" else "std::to_string(s.%s)" % m.name)
        body = parts[0] if len(parts) == 1 else ' + \'\\x1f\' + '.join(
            ("std::string(%s)" % p if i == 0 else p) for i, p in enumerate(parts))
        out.append("inline std::string key_of(const %s& s) { return %s; }" % (s.mirror, body))
    out.append("")
    out.append("// Every member of a sample in IDL order, as a tuple of references (for generic code such")
    out.append("// as bit-for-bit comparison).")
    for s in structs:
        members = ", ".join("s." + m.name for m in s.members)
        for const in ("const ", ""):
            out.append("inline auto fields(%s%s& s) { return std::tie(%s); }" % (const, s.mirror, members))
    out.append("")
    out.append("// Every sample type of the catalogue, for per-type code: X(FooSample) per type.")
    out.append("#define SCOLE_DDS_SAMPLE_TYPES(X) \\")
    for i, s in enumerate(structs):
        out.append("  X(%s)%s" % (s.mirror, " \\" if i + 1 < len(structs) else ""))
    out += ["", "}  // namespace scole::dds", ""]
    return "\n".join(out)


def from_wire(s, assign):
    """The from_wire() of one traits struct; assign(m) is the statement copying member m."""
    return (["  static %s from_wire(const Wire& w) {" % s.mirror, "    %s s;" % s.mirror]
            + ["    " + assign(m) for m in s.members] + ["    return s;", "  }"])


def traits_file(structs, idl_name, what, preamble, namespace, body):
    """A header of Traits<T> specializations in `namespace`, body(s) giving each one's members."""
    out = banner(idl_name, what) + preamble + ["", "namespace %s {" % namespace, "",
                                               "template <class T>", "struct Traits;", ""]
    for s in structs:
        out += ["template <>", "struct Traits<%s> {" % s.mirror] + body(s) + ["};", ""]
    out += ["}  // namespace %s" % namespace, ""]
    return "\n".join(out)


def cyclone_traits(s):
    wire = "%s_%s" % (s.module, s.name)
    strseq = [m for m in s.members if m.kind == "sequence" and m.elem == "string"]
    out = ["  using Wire = %s;" % wire]
    if strseq:
        out += ["  struct Lending {",
                "    std::vector<char*> %s;" % ", ".join(m.name for m in strseq), "  };"]
    else:
        out.append("  struct Lending {};")
    out.append("  static const dds_topic_descriptor_t& desc() { return %s_desc; }" % wire)
    out.append("  static void to_wire(const %s& s, Wire& w, Lending&%s) {"
               % (s.mirror, " l" if strseq else ""))
    for m in s.members:
        if m.kind == "primitive":
            out.append("    w.%s = s.%s;" % (m.name, m.name))
        elif m.kind == "string":
            out.append("    w.%s = lend(s.%s);" % (m.name, m.name))
        elif m.elem == "string":
            out.append("    lend(w.%s, s.%s, l.%s);" % (m.name, m.name, m.name))
        else:
            out.append("    lend(w.%s, s.%s);" % (m.name, m.name))
    out.append("  }")
    return out + from_wire(s, lambda m: ("s.%s = w.%s;" if m.kind == "primitive"
                                         else "copy(w.%s, s.%s);") % (m.name, m.name))


def fastdds_traits(s):
    out = ["  using Wire = %s::%s;" % (s.module, s.name),
           "  using PubSub = %s::%sPubSubType;" % (s.module, s.name),
           "  static void to_wire(const %s& s, Wire& w) {" % s.mirror]
    out += ["    w.%s(s.%s);" % (m.name, m.name) for m in s.members] + ["  }"]
    return out + from_wire(s, lambda m: "s.%s = w.%s();" % (m.name, m.name))


def gen_cyclone(structs, idl_name, header):
    preamble = [
        "// to_wire lends the sample's storage to the C struct (dds_write serializes before it",
        "// returns); Lending holds the char* arrays of string sequences meanwhile. from_wire copies.",
        '#include "common/dds/cyclone_wire.hpp"',
        '#include "idl/samples.hpp"',
        '#include "idl/cyclone/%s.h"' % header,
    ]
    return traits_file(structs, idl_name, "Cyclone DDS conversions of the sample structs",
                       preamble, "scole::dds::cyclone", cyclone_traits)


def gen_fastdds(structs, idl_name, header):
    preamble = [
        '#include "idl/samples.hpp"',
        '#include "idl/fastdds/%s.h"' % header,
        '#include "idl/fastdds/%sPubSubTypes.h"' % header,
    ]
    return traits_file(structs, idl_name,
                       "Fast DDS conversions of the sample structs (copies both ways)",
                       preamble, "scole::dds::fastdds", fastdds_traits)


def write(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--idl", required=True)
    ap.add_argument("--out-dir", required=True)
    args = ap.parse_args()
    idl_name = os.path.basename(args.idl)
    header = os.path.splitext(idl_name)[0]
    with open(args.idl, encoding="utf-8") as f:
        text = f.read()
    try:
        structs = Parser(text).parse()
        if not structs:
            raise IdlError(1, "unsupported IDL without any struct")
        seen = {}
        for s in structs:
            if s.mirror in seen:
                raise IdlError(s.line, "unsupported second struct named %s" % s.name)
            seen[s.mirror] = s
    except IdlError as e:
        print("%s:%d: %s" % (idl_name, e.line, e.message), file=sys.stderr)
        return 1
    out_dir = os.path.join(args.out_dir, "idl")
    os.makedirs(out_dir, exist_ok=True)
    write(os.path.join(out_dir, "samples.hpp"), gen_samples(structs, idl_name))
    write(os.path.join(out_dir, "cyclone_traits.hpp"), gen_cyclone(structs, idl_name, header))
    write(os.path.join(out_dir, "fastdds_traits.hpp"), gen_fastdds(structs, idl_name, header))
    return 0


if __name__ == "__main__":
    sys.exit(main())
