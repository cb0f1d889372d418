"""The report of scripts/experiments/experiments (issue 6, section 6): docs/results/experiments/README.md, written
from what the parts left in the folder, so a reader can follow every experiment without running
anything: what was run (each part's command, machine and date, from its own report's header),
the plots, and what they show (each part's "Reading", taken over as the part wrote it).

`scripts/experiments/experiments all` runs the parts one after another and then writes this report;
`scripts/experiments/experiments report` writes it again from the parts' reports in the folder.
"""
import results_header
import os
import re

# The parts in the order the report tells them: (file in the folder, title, what it answers).
PARTS = [
    ("tables.md", "The dissertation's tables, rerun",
     "Does SET keep the promises of the dissertation's chapter 7? Its own test scenes and "
     "tables, with its numbers printed beside ours."),
    ("scaling.md", "Scaling on the emulated hypercube",
     "How do wall time, rays/s and efficiency change from 1 to 32 ranks, over shared memory and "
     "TCP, and what does the iPSC/2 model predict for 2 to 128 nodes?"),
    ("load.md", "Load distribution over the AUs",
     "Where does the load go with consecutive and k-interleaved slice storage, 1 to 8 AUs, and "
     "which storage should a user pick?"),
    ("variants.md", "Chapter 8's variants, built and measured",
     "Do the variants the dissertation proposes and never ran (8.5's slice-object-lists and "
     "quadtrees, 8.6's intersection tree, 8.8's unmarking) do what it expects?"),
    ("peers.md", "Peers: SET against Embree, the octree and brute force",
     "How fast is SET on primary rays next to what a user would pick instead?"),
]


def _sections(text):
    """{heading: body} of the '## ' sections of a Markdown text, and the text before them."""
    parts = re.split(r"^## +(.+)$", text, flags=re.M)
    head, out = parts[0], {}
    for i in range(1, len(parts) - 1, 2):
        out[parts[i].strip()] = parts[i + 1].strip()
    return head, out


def _header_facts(head):
    """The Command / Machine / Date lines of a part's report header, as they are."""
    keep = []
    for line in head.splitlines():
        stripped = line.strip().lstrip("-").strip()
        if re.match(r"(Command|Commands|Machine|Binary|Tool|Date|Runs)\b", stripped):
            keep.append("- " + stripped.rstrip(" \\"))
    return keep


def _plots(text, folder):
    """The images a part's report shows that exist, as paths relative to the report."""
    found = []
    for alt, path in re.findall(r"!\[([^\]]*)\]\(([^)]+)\)", text):
        if os.path.exists(os.path.join(folder, path)):
            found.append((alt, path))
    return found


def _readings(sections):
    """A part's "Reading" section; or, for a part that reads each of its sections on its own
    (the tables), every section's "**Reading.**" paragraph under the section's title."""
    for key in sections:
        if key.lower().startswith("reading"):
            return key, sections[key]
    per_section = []
    for key, body in sections.items():
        for para in re.split(r"\n\s*\n", body):
            if para.strip().startswith("**Reading.**"):
                text = para.strip()[len("**Reading.**"):].strip()
                per_section.append(f"- **{key}.** {text}")
    return ("readings", "\n".join(per_section)) if per_section else (None, None)


def write_report(folder, commands):
    """Writes folder/README.md from the parts' reports found there; returns its path.
    `commands` maps a part's file to the command line that made it (for parts run now)."""
    lines = [results_header.header("Experiments: the report").rstrip("\n"), "",
             "Written by `scripts/experiments/experiments all` (or `scripts/experiments/experiments report` from the parts "
             "already in this folder). Each section below is one part "
             "of `scripts/experiments/experiments`; its full report, with every table, is the linked file. "
             "Every run of every part was checked bit for bit against the one-process run "
             "(pixels, hit map, `rays` statistics) where the part runs set_mpi distributed.", ""]
    missing = []
    for name, title, question in PARTS:
        path = os.path.join(folder, name)
        if not os.path.exists(path):
            missing.append(name)
            continue
        with open(path) as f:
            text = f.read()
        head, sections = _sections(text)
        lines += [f"## {title}", "", f"*{question}* Full report: [{name}]({name}).", ""]
        facts = _header_facts(head)
        if name in commands:
            facts = [f"- Command (this run): `{commands[name]}`"] + [x for x in facts if not x.startswith("- Command")]
        lines += facts + [""]
        plots = _plots(text, folder)
        # The overview plots first: a summary where the part has one, else the first two.
        summary = [p for p in plots if "summary" in p[1]] or plots[:2]
        for alt, p in summary[:3]:
            lines.append(f"![{alt}]({p})")
        if len(plots) > len(summary[:3]):
            lines.append("")
            lines.append(f"({len(plots) - len(summary[:3])} more plots in [{name}]({name}).)")
        key, reading = _readings(sections)
        if reading:
            # Headings inside a reading move one level down under this section's.
            reading = re.sub(r"^(#+) ", lambda m: "#" * (len(m.group(1)) + 1) + " ", reading, flags=re.M)
            lines += ["", f"### What it shows ({key.lower()}, from {name})", "", reading]
        lines.append("")
    if missing:
        lines += ["## Not run", "",
                  "These parts have no report in this folder yet: " + ", ".join(missing) +
                  " (run `scripts/experiments/experiments all`, or the part alone).", ""]
    out = os.path.join(folder, "README.md")
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(lines).rstrip() + "\n")
    os.replace(tmp, out)
    return out
