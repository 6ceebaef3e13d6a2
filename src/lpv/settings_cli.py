"""The renderer's settings on the command line, made from each Settings field's Option
(lpv/settings_spec.py): the flags of render, bench, compare and view, and the way back from
parsed arguments to Settings."""

from __future__ import annotations

from .settings import Settings, parse_size
from .settings_spec import kind, options

SIZE_FIELDS = ("width", "height")  # both from --size WIDTHxHEIGHT


def flag(f, o) -> str:
    """The field's flag: its Option's, else --name, or --no-name for a bool that is on."""
    if o.flag:
        return o.flag
    name = f.name.replace("_", "-")
    return f"--no-{name}" if kind(f) == "bool" and f.default else f"--{name}"


def help_text(f, o) -> str:
    """The Option's help with what the default is: argparse's %(default)s, the choices'
    list with the default first, or what None means."""
    if o.choices:
        order = [f.default] + [c for c in o.choices if c != f.default]
        listed = ", ".join(_choice(c, o.choices[c], c == f.default) for c in order if c)
        return f"{o.help}: {listed}" + (f" (default: {o.auto})" if f.default is None else "")
    if kind(f) == "bool":
        return o.help
    if f.default is None:
        return f"{o.help} (default: {o.auto})" if o.auto else o.help
    return f"{o.help} (default %(default)s)"


def _choice(value: str, what: str, default: bool) -> str:
    """'gathered (default: cells gather from the VPLs)', 'beam (default)', 'none'."""
    note = "default" + (f": {what}" if what else "") if default else what
    return f"{value} ({note})" if note else value


def add_arguments(p, size_default: str | None = None) -> None:
    """Every setting's flag on parser `p`, each stored under the field's name; --size's
    default is `size_default`, else the Settings'."""
    defaults = {f.name: f.default for f, _ in options(Settings)}
    size_default = size_default or "x".join(str(defaults[n]) for n in SIZE_FIELDS)
    p.add_argument("--size", default=size_default, help="WIDTHxHEIGHT (default %(default)s)")
    for f, o in options(Settings):
        if f.name in SIZE_FIELDS:
            continue
        extra = {"metavar": o.metavar} if o.metavar else {}
        if kind(f) == "bool":
            action = "store_false" if f.default else "store_true"
            p.add_argument(flag(f, o), dest=f.name, action=action, help=help_text(f, o))
        else:
            p.add_argument(
                flag(f, o),
                dest=f.name,
                type={"int": int, "float": float}.get(kind(f), str),
                default=f.default,
                help=help_text(f, o),
                **extra,
            )


def settings_from_args(args) -> Settings:
    """The Settings the parsed `args` ask for (checked by Settings: bad values exit 2)."""
    width, height = parse_size(args.size)
    fields = {
        f.name: getattr(args, f.name) for f, _ in options(Settings) if f.name not in SIZE_FIELDS
    }
    return Settings(width=width, height=height, **fields)


def to_argv(settings: Settings) -> list[str]:
    """The flags that give `settings` back (those that differ from the defaults, and --size)."""
    argv = ["--size", f"{settings.width}x{settings.height}"]
    for f, o in options(Settings):
        value = getattr(settings, f.name)
        if f.name in SIZE_FIELDS or value == f.default:
            continue
        argv += (
            [flag(f, o)]
            if kind(f) == "bool"
            else [flag(f, o), repr(value) if kind(f) == "float" else str(value)]
        )
    return argv
