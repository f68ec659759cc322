"""SVG documents parsed as XML, defused: the only place an SVG file's bytes become elements.

``parse_xml(data, name)`` → the root element (``xml.etree`` elements); ``split_tag(tag)`` →
``(namespace, local name)``, ``(None, "")`` for comments and processing instructions.

XML is parsed by defusedxml: entity declarations (billion laughs) and external entities are
refused (``GlyphError`` reason ``hostile-svg``); a bare ``<!DOCTYPE svg ...>`` pointing at the
W3C DTD (Illustrator writes one) is allowed because expat never fetches it. A compressed
(.svgz), empty or non-XML file is ``not-svg``; malformed or undecodable XML is ``bad-svg``.
"""
from __future__ import annotations

import re
from xml.etree.ElementTree import ParseError, TreeBuilder

from defusedxml.common import DefusedXmlException, EntitiesForbidden, ExternalReferenceForbidden
from defusedxml.ElementTree import DefusedXMLParser

from model.outline.files import beginning
from model.outline.glyph import GlyphError

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_NS = "http://www.w3.org/1999/xlink"


_W3C_DTD = re.compile(r"https?://www\.w3\.org/", re.I)


class _SvgXmlParser(DefusedXMLParser):
    """defusedxml with entities and external entities refused, and a DOCTYPE allowed only
    when it is an SVG one that names nothing but the W3C's DTD (never fetched by expat)."""

    def __init__(self, name: str):
        super().__init__(target=TreeBuilder(), forbid_dtd=True, forbid_entities=True, forbid_external=True)
        self._name = name

    def defused_start_doctype_decl(self, name, sysid, pubid, has_internal_subset):
        local = (name or "").rsplit(":", 1)[-1].lower()
        if local != "svg":
            raise GlyphError("not-svg", f"{self._name}: not an SVG file (it is a '{name}' document)")
        if sysid and not _W3C_DTD.match(sysid):
            raise GlyphError("hostile-svg", f"{self._name}: refused: the DOCTYPE refers to an outside file ({sysid})")


def parse_xml(data: bytes | str, name: str):
    head = data[:64].encode("utf-8", "replace") if isinstance(data, str) else bytes(data[:64])
    if head[:2] == b"\x1f\x8b":
        raise GlyphError("not-svg", f"{name}: a compressed SVG (.svgz) is not read; save it as plain SVG")
    utf16 = head[:2] in (b"\xff\xfe", b"\xfe\xff")
    stripped = head.lstrip(b"\xef\xbb\xbf").lstrip()
    if not stripped:
        raise GlyphError("not-svg", f"{name}: the file is empty")
    if not utf16 and not stripped.startswith(b"<"):
        raise GlyphError("not-svg", f"{name}: not an SVG file ({beginning(stripped, 16)}; an SVG begins with “<”)")
    parser = _SvgXmlParser(name)
    try:
        parser.feed(data)
        return parser.close()
    except GlyphError:
        raise
    except ExternalReferenceForbidden as e:
        raise GlyphError("hostile-svg", f"{name}: refused: it refers to an external entity ({e.sysid})") from None
    except EntitiesForbidden as e:
        if e.sysid:
            raise GlyphError("hostile-svg", f"{name}: refused: it declares an external entity '{e.name}' "
                             f"({e.sysid})") from None
        raise GlyphError("hostile-svg", f"{name}: refused: it declares XML entities ('{e.name}'), the way "
                         "entity-expansion attacks such as 'billion laughs' work; export a plain SVG") from None
    except DefusedXmlException as e:
        raise GlyphError("hostile-svg", f"{name}: refused: {e}") from None
    except ParseError as e:
        raise GlyphError("bad-svg", f"{name}: not well-formed XML ({e})") from None
    except (ValueError, UnicodeError, LookupError) as e:  # an unknown or broken encoding
        raise GlyphError("bad-svg", f"{name}: the XML cannot be decoded ({e})") from None


def split_tag(tag) -> tuple[str | None, str]:
    if not isinstance(tag, str):
        return None, ""  # comments and processing instructions
    if tag.startswith("{"):
        ns, local = tag[1:].split("}", 1)
        return ns, local
    return "", tag
