"""TOML files by built-in name or by path: robots, scenarios and sweeps are read one way."""

import tomllib
from pathlib import Path


def builtin_names(folder):
    """The names of the ``.toml`` files in a package folder (an ``importlib.resources`` traversable)."""
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def read_toml(name_or_path, folder, kind, error):
    """``(data, source, path)`` of the built-in ``kind`` of that name in ``folder`` (``path`` None)
    or of the TOML file at that path. Every failure raises ``error`` (an exception class) with
    one line that names the file: missing, not UTF-8 (a byte-order mark is allowed), not TOML."""
    name = str(name_or_path)
    names = builtin_names(folder)
    if name in names:
        text, source, path = folder.joinpath(name + ".toml").read_text(encoding="utf-8"), f"built-in {kind} {name}", None
    else:
        path = Path(name)
        if not path.is_file():
            raise error(f"no built-in {kind} or file named {name!r}; built-in: {', '.join(names)}")
        try:
            text = path.read_text(encoding="utf-8-sig")
        except UnicodeDecodeError:
            raise error(f"{path}: not a UTF-8 text file") from None
        except OSError as exc:
            raise error(f"{path}: cannot be read ({exc.strerror})") from None
        source = str(path)
    try:
        return tomllib.loads(text), source, path
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{source}: not valid TOML ({exc})") from None


def beside(name, folder):
    """``name`` as a file in ``folder`` where it is one there (a scenario named relative to the
    file that names it), else ``name`` itself (a built-in name, an absolute or a working-folder
    path); ``folder`` None: ``name``."""
    if folder is not None and not Path(name).is_absolute() and (Path(folder) / name).is_file():
        return str(Path(folder) / name)
    return name
