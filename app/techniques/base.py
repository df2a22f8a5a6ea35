"""What a technique is: options declared as data, and a Frame built from a state.

A technique never touches OpenGL, glfw or numpy rasterisation; it only describes. The window
derives its keys from the options, `texlab list` prints them, and the comparison grid walks
every state they allow.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field

from app.core.features import Features
from app.core.scene import Frame, ImageTexture
from app.errors import UsageError
from app.techniques.tolerances import DEFAULT_CAPS, Rules

State = Mapping[str, object]
Needs = Callable[[object, Features], "str | None"]
RESERVED_KEYS = frozenset("hpr")  # help, screenshot, reload: the window's own


@dataclass(frozen=True)
class Range:
    """A numeric option's values: every number from `minimum` to `maximum`. Keys move by
    `step`, or, on a `log` scale, multiply by 2 ** `step`. `integer` keeps whole numbers.
    `boundaries` are values where the picture changes in kind (a mipmap level boundary): the
    comparison grid samples either side of each. `names` are values that are not numbers
    (magnification's "fit"), after the numbers in key order. `grid`: values the comparison
    grid combines with every other option, as it does listed values (the rest of the
    samples are drawn one at a time)."""

    minimum: float
    maximum: float
    step: float
    log: bool = False
    integer: bool = False
    boundaries: tuple[float, ...] = ()
    names: tuple[str, ...] = ()
    grid: tuple = ()

    def __contains__(self, value) -> bool:
        if isinstance(value, str):
            return value in self.names
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return False
        if self.integer and value != int(value):
            return False
        return self.minimum <= value <= self.maximum

    def normal(self, number: float):
        """A number as the state holds it: an int for integer ranges, else a float."""
        return int(round(number)) if self.integer else float(number)

    def describe(self) -> str:
        text = f"{_number(self.minimum)} to {_number(self.maximum)}"
        if self.integer:
            text = f"a whole number from {text}"
        return text + "".join(f" or {name}" for name in self.names)

    def parse(self, text, name: str):
        if str(text).lower() in self.names:
            return str(text).lower()
        try:
            number = float(text)
        except (TypeError, ValueError):
            number = math.nan
        value = self.normal(number) if math.isfinite(number) else None
        if value is None or value not in self or (self.integer and number != value):
            raise UsageError(f"option {name}: {text!r} is not {self.describe()}")
        return value

    def stepped(self, value, delta: int):
        """One key press up (delta 1) or down (-1), clamped to the range; past an end, the
        names, and after them the numbers again from the other end."""
        if isinstance(value, str):
            index = self.names.index(value) + delta
            if 0 <= index < len(self.names):
                return self.names[index]
            return self.normal(self.minimum if delta > 0 else self.maximum)
        number = value * 2.0 ** (self.step * delta) if self.log else value + self.step * delta
        number = round(number / self.step) * self.step if not self.log else number
        if self.names and number > self.maximum + 1e-9 and value >= self.maximum:
            return self.names[0]
        if self.names and number < self.minimum - 1e-9 and value <= self.minimum:
            return self.names[-1]
        return self.normal(min(max(number, self.minimum), self.maximum))

    def samples(self, default) -> tuple:
        """The values the comparison grid draws: both ends, the midpoint (geometric on a log
        scale), the default, either side of each boundary, and the names."""
        if self.log:
            middle = math.sqrt(self.minimum * self.maximum)
        else:
            middle = (self.minimum + self.maximum) / 2
        numbers = [self.minimum, self.maximum, middle]
        for boundary in self.boundaries:
            offset = 1.0 if self.integer else self.step / 2
            numbers += [boundary - offset, boundary + offset]
        values = [default, *self.grid] + [self.normal(n) for n in numbers] + list(self.names)
        return tuple(dict.fromkeys(v for v in values if v in self))


@dataclass(frozen=True)
class Vector:
    """An option whose value is several numbers: a colour (`kind` "colour", RGBA or RGB in
    0..1), texture coordinates, a direction. Written `a,b,c` (or `#rrggbb` for a colour) or
    by one of `names`. Keys cycle through `names`; the grid draws each of them, and combines
    those in `grid` with every other option."""

    length: int
    minimum: float
    maximum: float
    kind: str = "numbers"  # colour, uv, direction: how a panel edits it
    names: Mapping[str, tuple] = field(default_factory=dict)
    grid: tuple = ()

    def __contains__(self, value) -> bool:
        return isinstance(value, tuple) and len(value) == self.length and all(
            isinstance(x, (int, float)) and self.minimum <= x <= self.maximum for x in value)

    def describe(self) -> str:
        text = (f"{self.length} numbers from {_number(self.minimum)} to "
                f"{_number(self.maximum)}, comma-separated")
        if self.kind == "colour":
            text += " (or #rrggbb)"
        return text + "".join(f" or {name}" for name in self.names)

    def parse(self, text, name: str):
        text = str(text).strip().lower()
        if text in self.names:
            return self.names[text]
        try:
            if self.kind == "colour" and text.startswith("#") and len(text) in (7, 9):
                numbers = [int(text[i:i + 2], 16) / 255 for i in range(1, len(text), 2)]
                numbers += [1.0] * (self.length - len(numbers))
            else:
                numbers = [float(part) for part in text.split(",")]
        except ValueError:
            numbers = []
        if self.kind == "colour":  # stored as 8-bit values, as texlab's colours all are
            numbers = [round(x * 255) / 255 for x in numbers]
            if len(numbers) == self.length - 1 == 3:
                numbers.append(1.0)  # r,g,b: opaque
        value = tuple(numbers)
        if value not in self or not all(math.isfinite(x) for x in value):
            raise UsageError(f"option {name}: {text!r} is not {self.describe()}")
        return value

    def stepped(self, value, delta: int):
        named = list(self.names.values())
        if not named:
            return value
        index = named.index(value) + delta if value in named else 0
        return named[index % len(named)]

    def samples(self, default) -> tuple:
        return tuple(dict.fromkeys([default, *self.grid, *self.names.values()]))


def _number(value: float) -> str:
    return f"{value:g}"


def format_value(value) -> str:
    """A value as the HUD, `--set` and file names write it: numbers without trailing zeros,
    vectors comma-separated."""
    if isinstance(value, tuple):
        return ",".join(f"{x:.4g}" for x in value)
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


@dataclass(frozen=True)
class Option:
    """One setting: its values (the first listed is not special; `default` is), the key that
    cycles it in the window (Shift cycles backwards), a one-line doc, and `gl`, which says what
    a value means in OpenGL terms for the HUD. `used_when` tells in which states the option
    matters; elsewhere it is shown as unused and the comparison grid does not vary it.
    `needs`, given a value and the context's Features, says why the value cannot be shown
    there (None: it can). `values` may be a Range or a Vector instead of a tuple: then
    `domain` holds it, and `values` the representative samples the grid draws."""

    name: str
    values: tuple
    default: object
    key: str
    doc: str
    gl: Callable[[object], str] = str
    used_when: Callable[[State], bool] = field(default=lambda state: True)
    needs: Needs | None = None
    domain: Range | Vector | None = None

    def __post_init__(self):
        if isinstance(self.values, (Range, Vector)):
            object.__setattr__(self, "domain", self.values)
            object.__setattr__(self, "values", self.domain.samples(self.default))
        if not self.accepts(self.default):
            raise ValueError(f"option {self.name}: default {self.default!r} is not a value")
        if len(self.key) != 1 or self.key in RESERVED_KEYS or self.key.isdigit():
            raise ValueError(f"option {self.name}: key {self.key!r} is reserved or not one letter")

    def accepts(self, value) -> bool:
        """Whether `value` is one of this option's values (not its name)."""
        if self.domain is not None:
            return value in self.domain
        return value in self.values

    def parse(self, text: str):
        """The value whose name is `text` (case does not matter); a number or numbers for a
        Range or Vector. Bad text raises UsageError naming the values allowed."""
        if self.domain is not None:
            return self.domain.parse(text, self.name)
        for value in self.values:
            if str(value).lower() == str(text).lower():
                return value
        choices = ", ".join(str(v) for v in self.values)
        raise UsageError(f"option {self.name}: unknown value {text!r} (choose {choices})")

    def step(self, value, delta: int = 1, features: Features | None = None):
        """The next (delta = 1) or previous (delta = -1) value, wrapping around, skipping
        those `features` cannot show. A Range moves by its step and stops at its ends."""
        if self.domain is not None:
            stepped = self.domain.stepped(value, delta)
            if features is not None and self.missing(stepped, features) is not None:
                return value
            return stepped
        index = self.values.index(value)
        for _ in self.values:
            index = (index + delta) % len(self.values)
            if features is None or self.missing(self.values[index], features) is None:
                break
        return self.values[index]

    def missing(self, value, features: Features) -> str | None:
        return self.needs(value, features) if self.needs else None


@dataclass(frozen=True)
class Inputs:
    """What a frame depends on besides the state: the viewport size (width, height), the
    time in seconds, and the user's own texture when one was given with --texture."""

    size: tuple[int, int]
    time: float = 0.0
    user_texture: ImageTexture | None = None


class Technique:
    """Subclasses set `name`, `title`, `summary`, `options`, `tolerances` and `showcase` (a
    tuple of state overrides for the gallery), and implement `frame`."""

    name: str
    title: str
    summary: str
    options: tuple[Option, ...]
    showcase: tuple[dict, ...] = ({},)
    # The models (compare.MODELS) the test grid checks every state under: the conformance
    # intervals on any driver, and llvmpipe's exact arithmetic where the driver is llvmpipe.
    grid_models: tuple[str, ...] = ("conformance", "llvmpipe")
    # How far the GPU may stray from the reference there, each bound with its measured
    # reason (app.techniques.tolerances): `tolerances` around one reference picture (every
    # technique declares its own), `caps` on the conformance intervals' unconstrained share.
    tolerances: Rules
    caps: Rules = DEFAULT_CAPS
    # A model from a file (app.meshfile.ModelFile, `--mesh FILE`) in place of the
    # technique's own object, where `draws_mesh_files`; see with_model.
    draws_mesh_files: bool = False
    model = None
    # The state overrides that show the user's own image (--texture FILE), its option
    # first; None: the technique has no texture of the user's to show.
    image_option: Mapping[str, str] | None = None

    def __init__(self):
        keys = [option.key for option in self.options]
        if len(set(keys)) != len(keys):
            raise ValueError(f"technique {self.name}: two options share a key")
        if not isinstance(getattr(self, "tolerances", None), Rules):
            raise ValueError(f"technique {self.name}: no tolerances declared")

    def frame(self, state: State, inputs: Inputs) -> Frame:
        """The picture of `state`, built from its canonical form: the window's keys reach raw
        combinations the comparison grid never draws, and an option that does not matter
        must not leak into the frame (an unused anisotropy once stalled llvmpipe for a
        minute per frame)."""
        return self.build(self.canonical(state), inputs)

    def build(self, state: State, inputs: Inputs) -> Frame:
        """The Frame of a canonical state: what each technique writes."""
        raise NotImplementedError

    def with_model(self, model) -> Technique:
        """This technique drawing `model` (a ModelFile) instead of its own object."""
        import copy

        configured = copy.copy(self)
        configured.model = model
        return configured

    def option(self, name: str) -> Option:
        for option in self.options:
            if option.name == name:
                return option
        names = ", ".join(option.name for option in self.options)
        raise UsageError(f"technique {self.name} has no option {name!r} (options: {names})")

    def state(self, overrides: Mapping[str, object] | None = None) -> dict:
        """A full state: defaults, then `overrides` (values or their names), validated."""
        state = {option.name: option.default for option in self.options}
        for name, value in (overrides or {}).items():
            option = self.option(name)
            state[name] = value if option.accepts(value) else option.parse(value)
        return state

    def canonical(self, state: State) -> dict:
        """The state with every option that does not matter in it set to its default: two
        states with the same canonical form draw the same picture."""
        return {option.name: state[option.name] if option.used_when(state) else option.default
                for option in self.options}

    def combinations(self) -> list[dict]:
        """Every distinct state of the options with listed values (all combinations of
        those that matter), ranges and vectors at their defaults. Worked out once per
        technique and options (the blend modes' 1.5 million raw combinations take seconds),
        each call returning dicts of its own."""
        return [dict(state) for state in self._once("combinations", self._combinations)]

    def _combinations(self) -> list[dict]:
        names = [option.name for option in self.options]
        listed = [option.values if option.domain is None else
                  (option.domain.grid or (option.default,)) for option in self.options]
        states = (self.canonical(dict(zip(names, values, strict=True)))
                  for values in itertools.product(*listed))
        return list(_distinct(states))

    def states(self) -> Iterator[dict]:
        """Every distinct state the comparison grid draws: the combinations; then each
        sample of each range or vector, one at a time, in states where it matters (spread
        over them: the grid grows by the samples, not by their product). Worked out once, as
        the combinations are; each call yields dicts of its own."""
        return (dict(state) for state in self._once("states", self._states))

    def _states(self) -> list[dict]:
        combinations = self.combinations()
        samples = []
        for option in (o for o in self.options if o.domain is not None):
            where = [state for state in combinations if option.used_when(state)]
            samples += [self.canonical({**where[n * 7 % len(where)], option.name: value})
                        for n, value in enumerate(option.values) if where]
        return list(_distinct(combinations + samples))

    def _once(self, name: str, work: Callable[[], list[dict]]) -> list[dict]:
        """work()'s result, kept for this technique's options (the very tuple: a copy given
        other options, as a test may make, works its own out)."""
        kept = self.__dict__.setdefault("_kept", {})
        options, result = kept.get(name, (None, None))
        if options is not self.options:
            result = work()
            kept[name] = (self.options, result)
        return result

    def states_with(self, settings: Mapping[str, object]) -> list[dict]:
        """The grid's states that have `settings` (names or values, as --set gives them).
        A range or vector has more values than the grid draws: a value given for one is set
        in each grid state where that option matters."""
        wanted = {name: self.option(name).parse(value) if isinstance(value, str) else value
                  for name, value in settings.items()}
        listed = {k: v for k, v in wanted.items() if self.option(k).domain is None}
        given = {k: v for k, v in wanted.items() if k not in listed}
        grid = self.combinations() if given else self.states()
        states = (self.canonical({**state, **given}) for state in grid
                  if all(state[k] == v for k, v in listed.items()))
        return [state for state in _distinct(states)
                if all(state[k] == v for k, v in given.items())]

    def unavailable(self, state: State, features: Features) -> str | None:
        """Why this context cannot draw `state` (`option=value: reason`), or None."""
        for option in self.options:
            if option.used_when(state):
                reason = option.missing(state[option.name], features)
                if reason:
                    return f"{option.name}={format_value(state[option.name])}: {reason}"
        return None

    def showcase_states(self) -> list[dict]:
        return [self.state(overrides) for overrides in self.showcase]

    def notes(self, state: State) -> list[str]:
        """Extra lines for the HUD about this state (a formula, say); none by default."""
        return []

    def describe(self, state: State) -> list[tuple[Option, str, str]]:
        """(option, value, OpenGL meaning or 'unused here') for the HUD and `texlab list`."""
        return [(option, format_value(state[option.name]),
                 option.gl(state[option.name]) if option.used_when(state) else "unused here")
                for option in self.options]


def _distinct(states) -> Iterator[dict]:
    """The states, each once (vectors and floats compared by their repr). A state whose
    values are the very objects of one seen before is known without the reprs (the
    combinations' millions of raw states share a few hundred value tuples; the objects are
    kept, so no id is reused)."""
    seen, known = set(), {}
    for state in states:
        values = tuple(state.values())
        ids = tuple(map(id, values))
        if ids in known:
            continue
        known[ids] = values
        key = tuple(map(repr, values))
        if key not in seen:
            seen.add(key)
            yield state


def state_label(state: State) -> str:
    """A state as a short file-name-safe label: values joined by '_'."""
    return "_".join(format_value(value).lower().replace(".", "p").replace(",", "-")
                    for value in state.values())
