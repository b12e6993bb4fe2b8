"""Orders of named things by what they read: Tarjan's strongly connected
components, a topological order and a shortest cycle, all without recursion
(a chain of 100,000 bindings is as fine as a short one). Shared by the
bindings of a block and the custom nodes of a file."""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable, Iterator
from typing import TypeVar

K = TypeVar("K", bound=Hashable)  # a binding's name, a custom node's (file, name)


def topological_order(
    names: list[K],
    deps: dict[K, list[K]],
    components: list[list[K]],
    cyclic: set[K],
) -> list[K]:
    """Dependencies first, otherwise source order; cycles broken arbitrarily.

    Tarjan's components (`strongly_connected`) come dependencies first, found by
    the same depth-first search: without a cycle each is one binding, in this
    order, so the search is run again only when there is a cycle."""
    if not cyclic:
        return [component[0] for component in components]
    order: list[K] = []
    state: dict[K, int] = {}  # 1 = in progress, 2 = done
    for root in names:
        if root in state:
            continue
        stack = [(root, 0)]
        state[root] = 1
        while stack:
            name, index = stack.pop()
            if index < len(deps[name]):
                stack.append((name, index + 1))
                dep = deps[name][index]
                if dep not in state:
                    state[dep] = 1
                    stack.append((dep, 0))
                continue
            state[name] = 2
            order.append(name)
    return order


def strongly_connected(names: list[K], deps: dict[K, list[K]]) -> list[list[K]]:
    """Tarjan's algorithm without recursion: the components, dependencies first."""
    index: dict[K, int] = {}
    low: dict[K, int] = {}
    on_stack: set[K] = set()
    stack: list[K] = []
    components: list[list[K]] = []
    work: list[tuple[K, Iterator[K]]] = []  # the search's path, each with its unseen deps

    def visit(name: K) -> None:
        index[name] = low[name] = len(index)
        stack.append(name)
        on_stack.add(name)
        work.append((name, iter(deps[name])))

    for root in names:
        if root in index:
            continue
        visit(root)
        while work:
            name, unseen = work[-1]
            for dep in unseen:
                if dep not in index:
                    visit(dep)
                    break
                if dep in on_stack:
                    low[name] = min(low[name], index[dep])
            else:  # every dependency seen: `name` is finished
                work.pop()
                if low[name] == index[name]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == name:
                            break
                    components.append(component)
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[name])
    return components


def cycle_path(members: list[K], deps: dict[K, list[K]]) -> list[K]:
    """A shortest cycle through the first member (breadth-first inside the component)."""
    start, inside = members[0], set(members)
    parent: dict[K, K] = {}
    queue = deque([start])
    while queue:
        name = queue.popleft()
        for dep in deps[name]:
            if dep not in inside:
                continue
            if dep == start:
                path = [name]
                while path[-1] != start:
                    path.append(parent[path[-1]])
                return list(reversed(path))
            if dep not in parent:
                parent[dep] = name
                queue.append(dep)
    return [start]
