"""The exact binding search of static matching, for one learned state against one observation, on bit sets.

:mod:`executive.matching` states the rule; here it is a constraint problem. The *positions* are the state's learned
entities in the rule's search order; a position's value is an observed entity of its type (a bit of the scene's
sorted view) or *unbound*. A binding satisfies the rule when

- R1: of each type T at most ``slack[T]`` positions are unbound;
- R2: for every two bound positions u -> o, v -> p, the perceptible labels seen on (o, p) are exactly the required
  (perceptible) labels of (u, v), and the other labels seen on (o, p) are among the state's labels of (u, v) (this
  is Algorithm 2: seen ⊆ state, and required ⊆ seen; an observed label that is perceptible is required when in the
  state);
- R3: every observed neighbour of a bound non-static observed entity is bound.

The rule's answer is the *first* binding in the order of the plain depth-first search (positions in order,
values in sorted id order, unbound last): the lexicographically least solution. It is found in two steps, both
exhaustive:

1. :meth:`BindingSearch.exists` decides whether any binding extends a partial one: forward checking on the
   domains (bit sets of observed entities), R1 counted per type (a position whose domain is empty must be
   unbound; pigeonhole), R3 as a set of observed entities that must be bound and still have a position to take
   them, branching on the most constrained choice — a position with the fewest values, or an observed entity
   that must be bound with the fewest positions that can take it — and skipping choices that a symmetry of the
   problem maps onto one already tried (two interchangeable unused observed entities, two interchangeable free
   learned positions with equal domains). Symmetric choices have symmetric subtrees, so existence is unchanged.
2. :meth:`BindingSearch.first` walks the positions in order; at each it keeps the first value that has a
   completion. A witness (a complete binding, from step 1) that agrees with the prefix answers for its own value
   without a new search; only earlier values are checked with :meth:`exists`.

The domains a search starts from may be narrowed beforehand by any sound filter (one that removes only values no
binding uses: :class:`executive.matching_index.EntityIndex`); the answer is the same.
"""

from __future__ import annotations

from array import array
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from executive.world import Category

Label = tuple[str, int]
LabelSet = frozenset[Label]
PairKey = tuple[LabelSet, LabelSet]
"""A learned ordered pair as the search needs it: (required = perceptible labels, every label)."""

UNASSIGNED = -2
UNBOUND = -1
_NO_LABELS: LabelSet = frozenset()


class PairKeys:
    """Small ints for the distinct :data:`PairKey` of a model (0: a pair with no labels)."""

    def __init__(self) -> None:
        self.keys: list[PairKey] = [(_NO_LABELS, _NO_LABELS)]
        self._ids: dict[PairKey, int] = {self.keys[0]: 0}
        self.by_required: dict[LabelSet, list[tuple[int, LabelSet]]] = {_NO_LABELS: [(0, _NO_LABELS)]}
        """Required labels -> the keys with them: (id, every label)."""
        self.unconstrained: list[int] = [0]
        """The keys without required labels (any unrelated observed pair fits them)."""
        self._fitting: dict[tuple[LabelSet, LabelSet], tuple[int, ...]] = {}

    def id(self, key: PairKey) -> int:
        kid = self._ids.get(key)
        if kid is None:
            kid = self._ids[key] = len(self.keys)
            self.keys.append(key)
            self.by_required.setdefault(key[0], []).append((kid, key[1]))
            if not key[0]:
                self.unconstrained.append(kid)
            self._fitting.clear()
        return kid

    def fitting(self, labels: LabelSet, perceptible: LabelSet) -> tuple[int, ...]:
        """The keys an observed pair with these labels, ``perceptible`` of them perceptible, fits: its perceptible
        labels are exactly the key's required ones, and the others among the key's labels (kept per labels seen)."""
        fits = self._fitting.get((labels, perceptible))
        if fits is None:
            other = labels - perceptible
            fits = self._fitting[(labels, perceptible)] = tuple(
                kid for kid, allowed in self.by_required.get(perceptible, ()) if other <= allowed)
        return fits


@dataclass(frozen=True)
class StateProblem:
    """One learned state, compiled for the search."""

    entities: tuple[str, ...]
    """The positions: learned entities in the rule's search order."""
    types: tuple[int, ...]
    """The type of each position, as an index into ``types_counted``."""
    kids: array
    """``kids[p * k + q]``: the :class:`PairKeys` id of the ordered pair (position p, position q)."""
    twins: tuple[int, ...]
    """Per position, its class of interchangeable learned entities (same type, category and labelled neighbours)."""
    count_by_type: tuple[int, ...]
    """Per type index, how many positions have it."""
    types_counted: tuple[tuple[str, int], ...]
    """(type name, how many positions have it), per type index."""
    shared_types: tuple[int, ...]
    """The type indexes of several positions (only there can positions outnumber their values)."""

    @classmethod
    def build(cls, order: Sequence[str], types: Mapping[str, str], pairs: Mapping[tuple[str, str], int],
              twin_keys: Mapping[str, object]) -> StateProblem:
        """``pairs``: ordered learned pair -> its :class:`PairKeys` id (pairs without labels: absent)."""
        k = len(order)
        pos = {u: i for i, u in enumerate(order)}
        kids = array("I", bytes(4 * k * k))
        for (u, v), kid in pairs.items():
            kids[pos[u] * k + pos[v]] = kid
        classes: dict[object, int] = {}
        twins = tuple(classes.setdefault(twin_keys[u], len(classes)) for u in order)
        names = tuple(sorted({types[u] for u in order}))
        index = {t: i for i, t in enumerate(names)}
        counts = [0] * len(names)
        for u in order:
            counts[index[types[u]]] += 1
        return cls(tuple(order), tuple(index[types[u]] for u in order), kids, twins, tuple(counts),
                   tuple(zip(names, counts)), tuple(t for t, n in enumerate(counts) if n > 1))


@dataclass
class SceneBits:
    """One observation as the search needs it: the view (entities of the model's types, sorted by id; entity i is
    bit i), what each sees of the others, and how many of each type must be the model's (rule 1)."""

    view: tuple[str, ...]
    types: tuple[str, ...]
    categories: tuple[Category, ...]
    type_bits: dict[str, int]
    nonstatic: tuple[bool, ...]
    neighbours: tuple[int, ...]
    """Bit set of each entity's observed neighbours."""
    labels: Mapping[tuple[str, str], LabelSet]
    """Ordered observed pair -> the labels seen on it (related pairs only)."""
    perceptible: Mapping[tuple[str, str], LabelSet]
    """Ordered observed pair -> the perceptible ones (pairs with none are absent)."""
    seen_counts: Mapping[str, int]
    keys: PairKeys
    _rows: list[list[int] | None] = field(default_factory=list)
    _for_types: dict[tuple[tuple[str, int], ...], tuple[list[int], int, list[int], int]] = field(default_factory=dict)
    _twins: list[int | None] = field(default_factory=list)
    _twin_ids: dict[object, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._rows = [None] * len(self.view)
        self._twins = [None] * len(self.view)

    def twin(self, i: int) -> int:
        """Entity i's class of interchangeable observed entities: same type, category and labelled neighbours (an
        entity alone of its type in view is in a class of its own). Computed when first asked."""
        twin = self._twins[i]
        if twin is None:
            o, t = self.view[i], self.types[i]
            key: object = i
            if self.type_bits[t] & (self.type_bits[t] - 1):  # others of its type in view
                near, view, labels = self.neighbours[i], self.view, self.labels
                related = []
                while near:
                    low = near & -near
                    near ^= low
                    p = view[low.bit_length() - 1]
                    related.append((p, labels[(o, p)]))
                key = (t, self.categories[i], frozenset(related))
            twin = self._twins[i] = self._twin_ids.setdefault(key, len(self._twin_ids))
        return twin

    def compat(self, i: int) -> list[int]:
        """Per pair key: the entities j that may be bound to v when entity i is bound to u and (u, v) has that key
        (the perceptible labels seen on (i, j) are exactly the pair's required labels, the others among its
        labels)."""
        row = self._rows[i]
        if row is None:
            keys = self.keys
            plain = ((1 << len(self.view)) - 1) & ~(self.neighbours[i] | 1 << i)
            row = [0] * len(keys.keys)
            for kid in keys.unconstrained:
                row[kid] = plain
            view, o, near = self.view, self.view[i], self.neighbours[i]
            while near:
                low = near & -near
                near ^= low
                pair = (o, view[low.bit_length() - 1])
                for kid in keys.fitting(self.labels[pair], self.perceptible.get(pair, _NO_LABELS)):
                    row[kid] |= low
            self._rows[i] = row
        return row

    def for_types(self, types_counted: tuple[tuple[str, int], ...]) -> tuple[list[int], int, list[int], int]:
        """What a search needs of the scene for a state of these types and counts, kept per types and counts (states
        alike share it; not to be changed): per type, its entities; the entities of other types; per type, how many
        positions may stay unbound (rule 1); the entities that rule 1 binds."""
        known = self._for_types.get(types_counted)
        if known is None:
            seen = self.seen_counts
            type_bits = [self.type_bits.get(t, 0) for t, _n in types_counted]
            forced = 0
            for bits, (t, count) in zip(type_bits, types_counted):
                if bits and seen.get(t, 0) == bits.bit_count() <= count:
                    forced |= bits
            names = {t for t, _n in types_counted}
            others = 0
            for t, bits in self.type_bits.items():
                if t not in names:
                    others |= bits
            known = self._for_types[types_counted] = (
                type_bits, others, [max(0, n - seen.get(t, 0)) for t, n in types_counted], forced)
        return known


class _Node:
    """A partial binding with the domains of its free positions (after forward checking)."""

    __slots__ = ("domains", "values", "free", "left", "image", "must")

    def __init__(self, domains: list[int], values: list[int], free: list[int], left: list[int], image: int,
                 must: int) -> None:
        self.domains = domains
        self.values = values
        self.free = free
        self.left = left
        """Per type index: how many more positions of that type may stay unbound."""
        self.image = image
        self.must = must
        """Observed entities that must be bound (rule 1, and rule 3 for the bound ones)."""


class BindingSearch:
    """The exact search for one state and one scene (see the module's docstring)."""

    def __init__(self, problem: StateProblem, scene: SceneBits, domains: Sequence[int] | None = None) -> None:
        """``domains``: per position, the observed entities it may take (None: any of its type)."""
        self.problem = problem
        self.scene = scene
        self._k = len(problem.entities)
        type_bits, self._others, slack, forced = scene.for_types(problem.types_counted)
        self._type_bits = type_bits
        if domains is None:
            start = [type_bits[t] for t in problem.types]
        else:
            start = [d & type_bits[t] for d, t in zip(domains, problem.types)]
        self._start = start
        self.root = self._propagate(start[:], [UNASSIGNED] * self._k, range(self._k), slack, 0, forced)

    def first(self) -> list[int] | None:
        """The first binding in the rule's order (per position: an observed entity's bit, or UNBOUND), or None."""
        node = self.root
        if node is None:
            return None
        witness = self.exists(node)
        if witness is None:
            return None
        p = self._agrees(witness)
        if p == self._k:
            return witness
        # Replay the witness up to the first position where a smaller value may have a completion, then walk on.
        for q in range(p):
            if node.values[q] == UNASSIGNED:
                child = self._assign(node, q, witness[q])
                assert child is not None, "a witness's value failed forward checking"
                node = child
        for p in range(p, self._k):
            if node.values[p] != UNASSIGNED:
                continue
            values = self._values(node.domains[p])
            if node.left[self.problem.types[p]] > 0:
                values.append(UNBOUND)
            for value in values:
                if value == witness[p]:
                    child = self._assign(node, p, value)
                    assert child is not None, "a witness's value failed forward checking"
                    node = child
                    break
                child = self._assign(node, p, value)
                if child is None:
                    continue
                found = self.exists(child)
                if found is not None:
                    node, witness = child, found
                    break
            else:  # pragma: no cover - the witness's value is among the values
                raise AssertionError("no value of a position extends the binding")
        return node.values

    def _agrees(self, witness: list[int]) -> int:
        """The first position at which the walk in order would try a value before the witness's (its domain, given
        the witness's earlier values, has a smaller one); the number of positions if none."""
        kids, k, compat = self.problem.kids, self._k, self.scene.compat
        bound: list[tuple[int, list[int]]] = []  # (position, compat row of its value)
        image = 0
        for p in range(k):
            d = self._start[p] & ~image
            for q, row in bound:
                d &= row[kids[q * k + p]]
            w = witness[p]
            if w == UNBOUND:
                if d:
                    return p
                continue
            if d & ((1 << w) - 1):
                return p
            bound.append((p, compat(w)))
            image |= 1 << w
        return k

    @staticmethod
    def _values(bits: int) -> list[int]:
        out = []
        while bits:
            low = bits & -bits
            out.append(low.bit_length() - 1)
            bits ^= low
        return out

    def exists(self, node: _Node) -> list[int] | None:
        """Some complete binding extending ``node`` (its values per position), or None when there is none."""
        if not node.free:
            return node.values
        problem, scene = self.problem, self.scene
        types = problem.types
        domains, left = node.domains, node.left
        forced = [q for q in node.free if not domains[q] & (domains[q] - 1) and left[types[q]] <= 0]
        if forced:
            child = self._assign_forced(node, forced)
            return None if child is None else self.exists(child)
        best, best_n = -1, 1 << 30
        for q in node.free:
            n = domains[q].bit_count() + (1 if left[types[q]] > 0 else 0)
            if n < best_n:
                best, best_n = q, n
                if n <= 1:
                    break
        pending = node.must & ~node.image
        if best_n > 1 and pending:
            # An observed entity that must be bound, with the fewest positions that can take it.
            target, takers = -1, list[int]()
            bits = pending
            while bits:
                low = bits & -bits
                bits ^= low
                can = [q for q in node.free if domains[q] & low]
                if target < 0 or len(can) < len(takers):
                    target, takers = low.bit_length() - 1, can
            if len(takers) < best_n:
                tried: list[tuple[int, int]] = []
                for q in takers:
                    sym = (problem.twins[q], domains[q])
                    if sym in tried:
                        continue
                    tried.append(sym)
                    child = self._assign(node, q, target)
                    if child is not None:
                        found = self.exists(child)
                        if found is not None:
                            return found
                return None
        seen_twins: set[int] = set()
        for value in self._values(domains[best]):
            twin = scene.twin(value)
            if twin in seen_twins:
                continue
            seen_twins.add(twin)
            child = self._assign(node, best, value)
            if child is not None:
                found = self.exists(child)
                if found is not None:
                    return found
        if left[types[best]] > 0:
            child = self._assign(node, best, UNBOUND)
            if child is not None:
                return self.exists(child)
        return None

    def _assign_forced(self, node: _Node, forced: Sequence[int]) -> _Node | None:
        """``node`` with each position of ``forced`` given the one value of its domain: they cannot stay unbound (no
        more of their type may), so every binding extending ``node`` gives them these values. All at once: the
        domains of the others narrowed by every new value, and each forced value checked against the others."""
        scene, kids, k = self.scene, self.problem.kids, self._k
        values = node.values[:]
        domains = node.domains[:]
        image, must = node.image, node.must
        free = node.free
        for p in forced:
            value = node.domains[p].bit_length() - 1
            values[p] = value
            image |= 1 << value
            if scene.nonstatic[value]:
                must |= scene.neighbours[value]
            row, of_p = scene.compat(value), kids[p * k:(p + 1) * k]
            for q in free:
                if q != p:
                    domains[q] &= row[of_p[q]]
        for p in forced:
            if not domains[p]:  # its value conflicts with another forced one's (two can never share one value)
                return None
        rest = [q for q in free if values[q] == UNASSIGNED]
        return self._propagate(domains, values, rest, node.left, image, must)

    def _assign(self, node: _Node, p: int, value: int) -> _Node | None:
        values = node.values[:]
        values[p] = value
        left = node.left
        image, must = node.image, node.must
        if value == UNBOUND:
            t = self.problem.types[p]
            if left[t] <= 0:
                return None
            left = left[:]
            left[t] -= 1
            return self._propagate(node.domains, values, node.free, left, image, must, skip=p)
        scene = self.scene
        image |= 1 << value
        if scene.nonstatic[value]:
            must |= scene.neighbours[value]
        return self._propagate(node.domains, values, node.free, left, image, must, skip=p,
                               row=scene.compat(value), base=p * self._k)

    def _propagate(self, domains: list[int], values: list[int], free: Sequence[int], left: list[int], image: int,
                   must: int, *, skip: int = -1, row: list[int] | None = None, base: int = 0) -> _Node | None:
        """The node of ``values`` with the free positions but ``skip``: with ``row`` (the compat row of the value
        just given to position ``skip``), their domains first narrowed by it (forward checking, on a copy); then
        positions left with no value are unbound, and the counts of rule 1 and rule 3 are checked per type."""
        types = self.problem.types
        if row is not None:
            domains = domains[:]
            of_skip = self.problem.kids[base:base + self._k]
        live = []
        copied = False
        union = [0] * len(left)
        count = [0] * len(left)
        for q in free:
            if q == skip:
                continue
            if row is not None:
                d = domains[q] = domains[q] & row[of_skip[q]]
            else:
                d = domains[q]
            t = types[q]
            if not d:
                if not copied:
                    left, copied = left[:], True
                if left[t] <= 0:
                    return None
                left[t] -= 1
                values[q] = UNBOUND
                continue
            live.append(q)
            union[t] |= d
            count[t] += 1
        for t in self.problem.shared_types:
            # Pigeonhole: at most popcount(union) of these positions can be bound; the others are unbound. (One
            # live position has a value: it cannot fail.)
            n = count[t]
            if n > 1 and n - union[t].bit_count() > left[t]:
                return None
        pending = must & ~image
        if pending:
            if pending & self._others:
                return None
            for t, bits in enumerate(self._type_bits):
                need = pending & bits
                if need and (need & ~union[t] or need.bit_count() > count[t]):
                    return None
        return _Node(domains, values, live, left, image, must)
