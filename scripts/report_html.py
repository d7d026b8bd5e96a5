#!/usr/bin/env python3
"""report.md -> report.html: the same report as one self-contained page (no network). Figures
are inlined as SVG (data: URIs; figures/NAME.png is replaced by its figures/NAME.svg sibling),
so the page opens anywhere. Converts the Markdown subset study-report writes: headings (with
GitHub-style anchors, so the table of contents works; a figure figures.sh did not make is
named in its place), paragraphs, pipe tables, images, links,
**bold**, *italic*. Standard library only. Usage: report_html.py OUT_DIR"""
import base64, html, os, re, sys


def anchor(title):
    return re.sub(r"[^a-z0-9 _-]", "", title.lower()).replace(" ", "-")


def inline(text, out):
    def image(m):
        alt, src = m.group(1), m.group(2)
        svg = os.path.join(out, re.sub(r"\.png$", ".svg", src))
        if not os.path.exists(svg):  # figures.sh makes no figure without data: say so in its place
            return f'<em class="missing">figure {html.escape(os.path.basename(src))} not made (no data)</em>'

        data = base64.b64encode(open(svg, "rb").read()).decode()
        return f'<img alt="{alt}" src="data:image/svg+xml;base64,{data}">'
    text = html.escape(text, quote=False)
    text = re.sub(r"!\[([^\]]*)\]\(([^)]+)\)", image, text)
    text = re.sub(r"\[([^\]]+)\]\(([^)]+)\)", r'<a href="\2">\1</a>', text)
    text = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", text)
    text = re.sub(r"(?<![\w*])\*([^*]+)\*(?![\w*])", r"<em>\1</em>", text)
    return text


def convert(md, out):
    body, para, lines, i = [], [], md.split("\n"), 0
    def flush():
        if para:
            body.append("<p>" + " ".join(inline(l, out) for l in para) + "</p>")
            para.clear()
    while i < len(lines):
        l = lines[i]
        h = re.match(r"(#{1,4}) (.*)", l)
        if h:
            flush()
            n, t = len(h.group(1)), h.group(2)
            body.append(f'<h{n} id="{anchor(t)}">{inline(t, out)}</h{n}>')
        elif l.startswith("|"):
            flush()
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                rows.append([c.strip() for c in lines[i].strip().strip("|").split("|")])
                i += 1
            head, rest = rows[0], [r for r in rows[1:] if not all(re.fullmatch(r"-+", c) for c in r)]
            body.append("<table><thead><tr>" + "".join(f"<th>{inline(c, out)}</th>" for c in head) + "</tr></thead><tbody>" +
                        "".join("<tr>" + "".join(f"<td>{inline(c, out)}</td>" for c in r) + "</tr>" for r in rest) +
                        "</tbody></table>")
            continue
        elif l.strip() == "":
            flush()
        else:
            para.append(l)
        i += 1
    flush()
    return "\n".join(body)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    md = open(os.path.join(out, "report.md")).read()
    title = md.split("\n", 1)[0].lstrip("# ")
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body {{ font-family: sans-serif; max-width: 1200px; margin: 2em auto; line-height: 1.4 }}
img {{ max-width: 100%; }} table {{ border-collapse: collapse; font-size: 0.85em; margin: 1em 0 }}
th, td {{ border: 1px solid #ccc; padding: 2px 6px; text-align: left }} th {{ background: #f0f0f0 }}</style>
</head><body>
{convert(md, out)}
</body></html>
"""
    tmp = os.path.join(out, ".report.html.tmp")
    open(tmp, "w").write(page)
    os.replace(tmp, os.path.join(out, "report.html"))


main()
