"""Regenerate the schema part of ``__init__.pyi`` from the model registry.

    python -m lustre._stubs            # print the block
    python -m lustre._stubs --write    # rewrite it in the installed or source __init__.pyi

The block sits between the BEGIN/END marker lines; a test checks that it matches.
"""

import pathlib
import sys

BEGIN = "# --- BEGIN generated from lustre.models() (python -m lustre._stubs --write) ---"
END = "# --- END generated ---"


def block() -> str:
    import lustre

    keys = ", ".join(f'"{m.key}"' for m in lustre.models())
    lines = [BEGIN, f"ModelKey = Literal[{keys}]", ""]
    for m in lustre.models():
        lines.append(f"# {m.key}: {m.title}")
        for p in m.params:
            lines.append(f"#   {p.describe()}")
    lines.append(END)
    return "\n".join(lines)


def rewrite(path: pathlib.Path) -> None:
    text = path.read_text()
    start, end = text.index(BEGIN), text.index(END) + len(END)
    path.write_text(text[:start] + block() + text[end:])


if __name__ == "__main__":
    if "--write" in sys.argv:
        rewrite(pathlib.Path(sys.argv[sys.argv.index("--write") + 1]) if len(sys.argv) > sys.argv.index("--write") + 1
                else pathlib.Path(__file__).with_name("__init__.pyi"))
    else:
        print(block())
