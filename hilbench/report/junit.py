"""Verdicts as JUnit XML (the common Jenkins/GitLab schema).

``<testsuites>`` → one ``<testsuite name tests failures errors skipped time>`` →
one ``<testcase classname name time>`` per criterion.  ``fail`` → ``<failure>``,
``skipped`` → ``<skipped>``; ``pass`` and ``marginal`` pass, with the measured value,
limit, margin and (for marginal) the word "MARGINAL" in ``<system-out>``.
"""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from pathlib import Path

from hilbench.report.requirements import Verdict

__all__ = ["junit_tree", "write_junit"]


def junit_tree(verdicts: Sequence[Verdict], suite: str, properties: Mapping[str, str] | None = None) -> ET.ElementTree:
    fails = sum(v.status == "fail" for v in verdicts)
    skipped = sum(v.status == "skipped" for v in verdicts)
    root = ET.Element(
        "testsuites",
        name="hilbench report",
        tests=str(len(verdicts)),
        failures=str(fails),
        errors="0",
        skipped=str(skipped),
        time="0",
    )
    ts = ET.SubElement(
        root,
        "testsuite",
        name=suite,
        tests=str(len(verdicts)),
        failures=str(fails),
        errors="0",
        skipped=str(skipped),
        time="0",
    )
    if properties:
        props = ET.SubElement(ts, "properties")
        for k, v in properties.items():
            ET.SubElement(props, "property", name=k, value=str(v))
    for vd in verdicts:
        tc = ET.SubElement(ts, "testcase", classname=f"{suite}.{vd.metric}", name=vd.criterion, time="0")
        if vd.status == "fail":
            f = ET.SubElement(
                tc, "failure", message=vd.message, type="LimitViolation" if vd.value is not None else "NotComputed"
            )
            f.text = f"{vd.message}\nsource: {vd.source}"
        elif vd.status == "skipped":
            ET.SubElement(tc, "skipped", message=vd.message)
        else:
            out = ET.SubElement(tc, "system-out")
            out.text = f"{'MARGINAL: ' if vd.status == 'marginal' else ''}{vd.message}\nsource: {vd.source}"
    ET.indent(root)
    return ET.ElementTree(root)


def write_junit(
    path: str | Path, verdicts: Sequence[Verdict], suite: str, properties: Mapping[str, str] | None = None
) -> Path:
    p = Path(path)
    from hilbench.atomicio import write_text_atomic

    buf = io.BytesIO()
    junit_tree(verdicts, suite, properties).write(buf, encoding="utf-8", xml_declaration=True)
    write_text_atomic(p, buf.getvalue().decode("utf-8"))
    return p
