#!/usr/bin/env python3
"""Checks every #include of RoboClean's sources against the component graph.

The graph is the one cmake/components.cmake declares (the build writes it to components.json):
each component is a folder (or, for a program, its main file) and the components it may use.
A file belongs to the component with the longest matching folder; each "quoted" include must
name a header of that component or of one it uses. Components marked pure (base, agents) may
not include I/O headers. The graph must be acyclic and must match the table that
docs/architecture.md draws between its <!-- components:begin/end --> markers.

--self-test adds a forbidden include to a copy of a real file and checks that it is caught.
"""
import argparse
import json
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)
# What a pure component may not include: sockets, curl, sqlite, D-Bus, HTTP, TLS, Eigen, TOML.
IO_HEADERS = re.compile(
    r'^(sys/socket\.h|netinet/|arpa/|curl/|sqlite3\.h|systemd/|sdbus-c\+\+/|httplib\.h|openssl/|'
    r'Eigen/|toml\+\+/|bluetooth/|termios\.h|poll\.h|fcntl\.h|unistd\.h)')
SOURCE_DIRS = ('base', 'agents', 'simulator_backend', 'neato_client', 'nir_sensor', 'daemon')


def owner(path, graph):
    best = None
    for name, c in graph.items():
        d = c['dir']
        if path == d or path.startswith(d + '/'):
            if best is None or len(d) > len(graph[best]['dir']):
                best = name
    return best


def check_file(path, text, graph, problems):
    me = owner(path, graph)
    if me is None:
        problems.append(f'{path}: belongs to no component (add it to cmake/components.cmake)')
        return
    allowed = {me, *graph[me]['uses']}
    for m in INCLUDE.finditer(text):
        kind, header = m.group(1), m.group(2)
        line = text.count('\n', 0, m.start()) + 1
        if kind == '<':
            if graph[me]['pure'] and IO_HEADERS.match(header):
                problems.append(f'{path}:{line}: <{header}> is I/O; {me} is pure')
            continue
        target = owner(header, graph)
        if target is None:
            problems.append(f'{path}:{line}: "{header}" is in no component')
        elif target not in allowed:
            uses = ', '.join(sorted(graph[me]['uses'])) or 'nothing'
            problems.append(f'{path}:{line}: {me} may not include "{header}" ({target}); '
                            f'{me} uses {uses}')


def find_cycle(graph):
    state = {}

    def visit(n, stack):
        state[n] = 'open'
        for u in graph[n]['uses']:
            if u not in graph:
                return stack + [n, u + ' (undeclared)']
            if state.get(u) == 'open':
                return stack + [n, u]
            if u not in state:
                found = visit(u, stack + [n])
                if found:
                    return found
        state[n] = 'done'
        return None

    for n in graph:
        if n not in state:
            found = visit(n, [])
            if found:
                return found
    return None


def documented_graph(doc):
    if not doc.is_file():
        return None
    text = doc.read_text()
    m = re.search(r'<!-- components:begin -->(.*?)<!-- components:end -->', text, re.S)
    if not m:
        return None
    rows = {}
    for line in m.group(1).splitlines():
        cells = [c.strip() for c in line.strip().strip('|').split('|')]
        if len(cells) < 3 or not cells[0].startswith('`'):
            continue
        name = cells[0].strip('`')
        uses = sorted(u.strip().strip('`') for u in cells[2].split(',') if u.strip() not in ('', '—'))
        rows[name] = uses
    return rows


def sources(root):
    for d in SOURCE_DIRS:
        for p in sorted((root / d).rglob('*')):
            if p.suffix in ('.cpp', '.hpp') and p.is_file():
                yield p.relative_to(root).as_posix(), p


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--graph', required=True, type=pathlib.Path)
    ap.add_argument('--root', required=True, type=pathlib.Path)
    ap.add_argument('--self-test', action='store_true')
    args = ap.parse_args()
    graph = json.loads(args.graph.read_text())

    if args.self_test:
        # agents/ is pure and uses only base: both kinds of violation must be reported.
        probe = 'agents/zone.cpp'
        text = (args.root / probe).read_text()
        for bad, expect in (('#include "daemon/store/store.hpp"\n', 'may not include'),
                            ('#include <curl/curl.h>\n', 'is I/O')):
            problems = []
            check_file(probe, bad + text, graph, problems)
            if not any(expect in p for p in problems):
                print(f'self-test: {bad.strip()} in {probe} was not reported')
                return 1
            print(f'self-test: caught {problems[0]}')
        return 0

    problems = []
    cycle = find_cycle(graph)
    if cycle:
        problems.append('the component graph has a cycle: ' + ' -> '.join(cycle))
    for rel, p in sources(args.root):
        check_file(rel, p.read_text(), graph, problems)
    doc = documented_graph(args.root / 'docs' / 'architecture.md')
    built = {n: sorted(c['uses']) for n, c in graph.items()}
    if doc is None:
        problems.append('docs/architecture.md: no <!-- components:begin/end --> table')
    elif doc != built:
        for n in sorted(set(doc) | set(built)):
            if doc.get(n) != built.get(n):
                problems.append(f'docs/architecture.md: {n} uses {doc.get(n)} there, '
                                f'{built.get(n)} in cmake/components.cmake callers')
    for p in problems:
        print(p)
    print(f'{len(graph)} components, {sum(1 for _ in sources(args.root))} files, '
          f'{len(problems)} problems')
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
