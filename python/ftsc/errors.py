"""Exceptions raised by ftsc (the Rust core raises these same classes)."""

from __future__ import annotations

import difflib
import reprlib
from collections.abc import Iterable
from typing import Any

#: The longest a value is quoted in a message (characters, "…" included).
QUOTE_LIMIT = 200
#: The longest a whole message gets (the core's too): beyond it the middle goes.
MESSAGE_LIMIT = 1000

_REPR = reprlib.Repr()
_REPR.maxstring = _REPR.maxother = _REPR.maxlong = QUOTE_LIMIT - 20
_REPR.maxlist = _REPR.maxtuple = _REPR.maxset = _REPR.maxfrozenset = _REPR.maxdeque = _REPR.maxarray = 12
_REPR.maxdict = 6
_REPR.maxlevel = 4
_REPR.fillvalue = "…"  # type: ignore[attr-defined]  # Python >= 3.11 (typeshed has it from 3.11); "..." before


def quote(value: Any) -> str:
    """`value` as messages show it: its ``repr`` cut to :data:`QUOTE_LIMIT`
    characters, so an error about a 10 MB value stays one readable line.

    Parameters
    ----------
    value : object
        Anything; long strings, long or deep lists and big numbers are elided with
        "…", a failing ``repr`` becomes ``<TypeName>``.

    Returns
    -------
    str
        One line.

    Examples
    --------
    >>> quote("p")
    "'p'"
    >>> len(quote("x" * 10_000)) <= QUOTE_LIMIT
    True
    """
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 512:
        return f"<an integer of about {int(value.bit_length() * 0.30103) + 1} digits>"
    try:
        text = _REPR.repr(value)
    except Exception:  # a repr that fails, or recursion in a user's type
        text = f"<{type(value).__name__}>"
    return shorten(" ".join(text.split()) if "\n" in text else text)


def name(where: object) -> str:
    """A field path or a file name as messages show it: as it is when printable and
    without spaces, else quoted (so a key with a newline cannot break the
    message's one line); long ones cut by :func:`shorten`.

    Parameters
    ----------
    where : object
        The path or name (its ``str`` is used).

    Returns
    -------
    str

    Examples
    --------
    >>> name("controller.position.p")
    'controller.position.p'
    >>> name("my file.toml")
    "'my file.toml'"
    """
    text = str(where)
    if text and text.isprintable() and not any(c.isspace() for c in text):
        return shorten(text)
    return quote(text)


def one_line(text: object, limit: int = QUOTE_LIMIT) -> str:
    """Another library's message (pyarrow, zipfile, json, …) as a part of ours:
    its whitespace runs, newlines included, made single spaces, then
    :func:`shorten`.

    Parameters
    ----------
    text : object
        The message (its ``str`` is used).
    limit : int
        The longest result, in characters.

    Returns
    -------
    str
    """
    return shorten(" ".join(str(text).split()), limit)


def shorten(text: str, limit: int = QUOTE_LIMIT) -> str:
    """`text` with its middle replaced by "…" when it is longer than `limit`.

    Parameters
    ----------
    text : str
    limit : int
        The longest result, in characters ("…" included).

    Returns
    -------
    str

    Examples
    --------
    >>> shorten("abcdefghij", 5)
    'ab…ij'
    """
    if len(text) <= limit:
        return text
    head = (limit - 1) * 2 // 3
    return text[:head] + "…" + text[len(text) - (limit - 1 - head) :]


def closest(name: Any, valid: Iterable[str]) -> str | None:
    """The valid name closest to `name`: difflib's ratio at least 0.5 (as
    :func:`difflib.get_close_matches`), the first in `valid` of names equally
    close; None when none is close or `name` is no string.

    Examples
    --------
    >>> closest("IAE.q", ["IAE.x", "IAE.y", "ISE.x"])
    'IAE.x'
    """
    # a name of a megabyte is no misspelling: difflib would take long to say so
    if not isinstance(name, str) or len(name) > 100:
        return None
    # get_close_matches breaks ties by the larger string ('IAE.z' for 'IAE.q'); the
    # first in the caller's order reads better
    matcher = difflib.SequenceMatcher()
    matcher.set_seq2(name)
    best, score = None, 0.5
    for v in valid:
        matcher.set_seq1(v)
        if matcher.real_quick_ratio() >= score and matcher.quick_ratio() >= score:
            r = matcher.ratio()
            if r > score or (best is None and r >= score):
                best, score = v, r
    return best


def did_you_mean(name: Any, valid: Iterable[str]) -> str:
    """The hint a message about an unknown name ends in: the closest valid name.

    Parameters
    ----------
    name : object
        The name given.
    valid : iterable of str
        The names allowed there.

    Returns
    -------
    str
        ``"; did you mean 'IAE.x'?"``, or ``""`` when none is close (difflib's
        ratio below 0.5, as :func:`difflib.get_close_matches`) or `name` is no
        string. Of names equally close, the first in `valid`.

    Examples
    --------
    >>> did_you_mean("IAE.q", ["IAE.x", "IAE.y", "ISE.x"])
    "; did you mean 'IAE.x'?"
    >>> did_you_mean("xyz", ["IAE.x"])
    ''
    """
    best = closest(name, valid)
    return f"; did you mean {best!r}?" if best is not None else ""


class FtscError(Exception):
    """Base class of every ftsc error."""


class ConfigError(FtscError, ValueError):
    """A scenario field is unknown, of the wrong type, or outside what is allowed.

    The message names the field path, the value and the rule, e.g.
    ``controller.position.p = 6: p and r must be odd integers with p > r > 0, below 1e15``;
    it is one line of at most :data:`MESSAGE_LIMIT` characters, whoever raised it
    (the core's messages too).
    """

    def __init__(self, *args: Any):
        if args and isinstance(args[0], str) and (len(args[0]) > MESSAGE_LIMIT or not args[0].isprintable()):
            args = (one_line(args[0], MESSAGE_LIMIT), *args[1:])
        super().__init__(*args)


class FileFormatError(ConfigError):
    """A file that :func:`ftsc.load` or :func:`ftsc.load_montecarlo` cannot take:
    unreadable, not the format its name says, or inconsistent (an array of the
    wrong shape, a missing column, metadata that does not parse). The message
    names the file and what is wrong with it."""


class DivergenceError(FtscError, RuntimeError):
    """A run whose state became non-finite or left ``|x| <= 1e12``
    (docs/semantics.md §21).

    Attributes
    ----------
    message : str
        What diverged, and when.
    t : float
        Time of the first state out of range (s).
    state : ndarray or None
        From :func:`ftsc.simulate`, the plant's 12 states there
        (docs/semantics.md §21): ``[P, η, Ṗ, η̇]``, or ``[P, η, v, ω]`` with body
        rates ``ω`` for the rigid body. From :class:`ftsc.Plant`, ``[P, η, Ṗ, η̇]``
        of the last state in range.
    result : SimResult or None
        From :func:`ftsc.simulate`: everything recorded before, with
        ``success = False``.
    partial : dict or None
        The core's raw partial recording (what `result` is built from).
    vehicles : list of int
        From :meth:`ftsc.Plant.step` only: the vehicles that diverged in that step.
    """

    # set by Plant.step and Controller.step only (no class attribute: absent elsewhere)
    vehicles: list[int]

    def __init__(self, message: str, t: float = float("nan"), state: Any = None, partial: Any = None):
        super().__init__(message)
        self.message = message
        self.t = t
        self.state = state
        self.partial = partial
        # a SimResult or None (Any: importing ftsc.result here, even for typing, would make an import cycle)
        self.result: Any = None

    def __str__(self) -> str:
        return self.message

    def __reduce__(self):
        return (type(self), (self.message, self.t, self.state, self.partial))


class NumericalWarning(UserWarning):
    """A run finished, but its RK4 step or control period does not resolve a fast
    mode of its scenario (the command filter, an observer, the motor lag), so its
    numbers are doubtful; the message names the field that sets the mode and the
    step to use instead (docs/semantics.md §25)."""
