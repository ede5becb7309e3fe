"""YAML bytes -> a frozen :class:`~robotspec.spec.model.RobotSpec`.

The format is robotspec version 1 (docs/spec-format.md). Every value keeps the
line and column of its YAML node so that an error reads
``arm.yaml:14:12: link 3: prismatic joint's d 'l3' does not contain its variable d3``.
The loader collects every error it can find in one pass and raises them together
as a :class:`~robotspec.spec.errors.SpecError`; warnings are kept on the spec.

The loader's parts: :mod:`robotspec.spec.yaml_nodes` (the bounded YAML reader
and the generic node readers), :mod:`robotspec.spec.loader_links` (the links),
:mod:`robotspec.spec.loader_sections` (parameters, coordinates, springs,
configurations) and :mod:`robotspec.spec.model` (the dataclasses); this module reads
the top level and puts the spec together. :mod:`robotspec.spec.loader` is the entry
that reads a file, YAML or URDF.
"""

from __future__ import annotations

import difflib
import hashlib
from types import MappingProxyType

import sympy
import yaml

from robotspec.spec.errors import Diagnostic, SpecError
from robotspec.spec.loader_links import LinkReader
from robotspec.spec.loader_sections import SectionReader
from robotspec.spec.model import Parameter, RobotSpec
from robotspec.spec.loops import read_loops
from robotspec.spec.yaml_nodes import BoundedYAMLReader, GeneratedYAMLReader, kind, scalar_value, stem, suggest

FORMAT_VERSION = 1
CONVENTIONS = ("standard", "modified")

TOP_KEYS = ("robotspec", "name", "description", "source", "convention", "coordinates", "parameters",
            "gravity", "links", "base", "tool", "end_effector", "configurations", "springs", "loops", "base_frame")
LINK_KEYS = ("name", "joint", "variable", "parent", "a", "alpha", "d", "theta", "mass", "com",
             "inertia", "limits", "velocity_limit", "effort_limit", "spring", "damping", "motor", "friction",
             "origin", "axis", "value", "mass_bounds", "com_box")

MAX_SPEC_BYTES = 1_000_000
"""A spec larger than this is refused before it is parsed (the shipped ones are under 10 kB)."""


def loads_spec(data: bytes | str, path: str = "<spec>", generated: bool = False) -> RobotSpec:
    """Validate YAML text ``data`` (reported as coming from ``path``).

    ``generated``: the text is robotspec's own, written from a URDF that was
    read within the URDF reader's bounds (robotspec.spec.urdf_xml), so the
    spec size bound does not apply and libyaml composes it (its few levels of
    nesting are robotspec's).
    """
    return _Loader(path, data, generated).load()


class _Loader(LinkReader, SectionReader):
    """One pass over the YAML node tree, collecting diagnostics as it goes."""

    def __init__(self, path: str, data: bytes | str, generated: bool = False):
        super().__init__(path)
        self.generated = generated
        self.data = data if isinstance(data, bytes) else data.encode()

    # -- entry ----------------------------------------------------------------
    def load(self) -> RobotSpec:
        if len(self.data) > MAX_SPEC_BYTES and not self.generated:
            raise SpecError([Diagnostic(self.path, 1, 1, f"the spec is larger than {MAX_SPEC_BYTES:,} bytes; "
                                        "expected a smaller file (the format's bound)")])
        try:
            text = self.data.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise SpecError([Diagnostic(self.path, 1, 1, f"not UTF-8 text (byte {exc.start}); expected a YAML file")]) from None
        try:
            documents = list(yaml.compose_all(text, Loader=GeneratedYAMLReader if self.generated else BoundedYAMLReader))
        except yaml.reader.ReaderError as exc:  # a character YAML does not allow; located by its offset
            before = text[:exc.position]
            line, col = before.count("\n") + 1, exc.position - (before.rfind("\n") + 1) + 1
            character = f"U+{exc.character:04X}" if isinstance(exc.character, int) else repr(exc.character)
            raise SpecError([Diagnostic(self.path, line, col, f"not valid YAML: the character {character} is not "
                                        "allowed in YAML text")]) from None
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
            line, col = (mark.line + 1, mark.column + 1) if mark else (1, 1)
            problem = getattr(exc, "problem", None) or str(exc)
            raise SpecError([Diagnostic(self.path, line, col, f"not valid YAML: {problem}")]) from None
        if len(documents) != 1 or documents[0] is None:
            count = "no" if not documents or documents[0] is None else str(len(documents))
            raise SpecError([Diagnostic(self.path, 1, 1, f"found {count} YAML documents; expected one mapping with "
                                        "'robotspec', 'convention' and 'links'")])
        root = documents[0]
        self.check_tags(root)
        self.fail()
        if not isinstance(root, yaml.MappingNode):
            self.error(root, f"the spec is {kind(root)}; expected a mapping with 'robotspec', 'convention' and 'links'")
            self.fail()
        top = self.mapping(root, TOP_KEYS, "the spec")
        for required in ("robotspec", "links"):
            if required not in top:
                self.error(root, f"missing required key '{required}'")
        if "convention" not in top and "links" in top and _has_dh_link(top["links"]):
            self.error(root, "missing required key 'convention' (some link is a DH row); expected "
                       "convention: standard or modified")
        self.fail()
        return self.build(root, top)

    def build(self, root, top) -> RobotSpec:
        version = self.scalar(top["robotspec"])
        if type(version) is not int:
            self.error(top["robotspec"], f"'robotspec' is {kind(top['robotspec'])}; expected the format version "
                       f"{FORMAT_VERSION}")
        elif version != FORMAT_VERSION:
            self.error(top["robotspec"], f"unsupported format version {version!r}; expected robotspec: {FORMAT_VERSION}")
        convention = self.word(top["convention"], "'convention'", "'standard' or 'modified'") \
            if "convention" in top else "general"
        if "convention" in top and convention is not None and convention not in CONVENTIONS:
            close = difflib.get_close_matches(str(convention), CONVENTIONS, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            self.error(top["convention"], f"unknown convention {convention!r}{hint}; expected 'standard' or 'modified'")
        name = self.text(top.get("name"), "name") or stem(self.path)
        description = self.text(top.get("description"), "description") or ""
        source = self.text(top.get("source"), "source") or ""
        base_frame = self.text(top.get("base_frame"), "base_frame") or "base_link"

        parameters = self.parameters(top.get("parameters"))
        self.values = {p.symbol: p.value for p in parameters if p.value is not None}
        link_nodes = self.sequence(top["links"], "links")
        if not link_nodes and isinstance(top["links"], yaml.SequenceNode):
            self.error(top["links"], "'links' is empty; expected at least one link")
            self.fail()
        link_maps = [self.mapping(node, LINK_KEYS, f"link {i}") if isinstance(node, yaml.MappingNode)
                     else self.not_mapping(node, f"link {i}") for i, node in enumerate(link_nodes, 1)]
        coordinates, explicit = self.coordinates(top.get("coordinates"), link_maps)
        self.coordinate_set = frozenset(coordinates)
        self.check_output_names(coordinates, link_maps)
        if "g" not in self.names:
            g = sympy.Symbol("g", real=True)
            parameters.append(Parameter("g", g, sympy.Float(9.81)))
            self.names["g"] = g
        self.fail()

        values = self.values
        links = self.links(link_nodes, link_maps, coordinates, explicit, values)
        if explicit and not self.errors:  # an entry refused above would make a coordinate look unused
            self.check_coordinates_used(coordinates, links)
        gravity = self.vector(top["gravity"], "gravity") if "gravity" in top else (
            sympy.Integer(0), sympy.Integer(0), -self.gravity_magnitude())
        base = self.transform(top.get("base"), "base")
        tool = self.transform(top.get("tool"), "tool")
        end_effector = len(links)
        if "end_effector" in top:
            wanted = self.word(top["end_effector"], "'end_effector'", "a link's name")
            names = [link.name for link in links]
            if wanted in names:
                end_effector = names.index(wanted) + 1
            elif wanted is not None:
                self.error(top["end_effector"], f"end_effector {wanted!r} is not a link{suggest(str(wanted), names)}; "
                           "expected one of " + ", ".join(names))
        springs = self.point_springs(top.get("springs"), links)
        loops = read_loops(self, top.get("loops"), links, coordinates)
        self.fail()
        configurations = self.configurations(top.get("configurations"), coordinates, links, values)
        self.fail()
        return RobotSpec(
            name=str(name), path=self.path, convention=convention, coordinates=tuple(coordinates),
            parameters=tuple(parameters), links=tuple(links), gravity=gravity, base=base, tool=tool,
            end_effector=end_effector, configurations=MappingProxyType(configurations),
            springs=tuple(springs), description=description, source=source, base_frame=base_frame,
            content_hash=hashlib.sha256(self.data).hexdigest(), warnings=tuple(self.warnings),
            expressions=tuple(self.located), loops=loops)



def _has_dh_link(node) -> bool:
    """Some link in the ``links`` node is written as a DH row (no origin, axis or value)."""
    if not isinstance(node, yaml.SequenceNode):
        return True
    for item in node.value:
        keys = {scalar_value(k) for k, _ in item.value} if isinstance(item, yaml.MappingNode) else set()
        if not keys & {"origin", "axis", "value"}:
            return True
    return False
