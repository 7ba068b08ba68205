#!/usr/bin/env python3
"""No-heap check for lib/ that tells Eigen's unreachable blocking fallback apart from real heap use.

Usage: check_no_heap.py --nm <nm> --objdump <objdump> <lib.a>

`nm -u` alone cannot pass on an archive that instantiates Eigen level-3 products: every driver
(general_matrix_matrix_product<...>::run and friends) contains a malloc fallback for a blocking
object without buffers. With fixed-size operands Eigen always hands the driver a
gemm_blocking_space whose buffers are static arrays, so that fallback never runs; a dynamic-size
product instead builds the dynamic blocking space, which allocates and frees in the *caller*.
So the drivers may reference the heap, and so may Eigen's allocation wrappers on their behalf, but
no other function may reach it. Exceptions are never allowed.
"""
import argparse
import bisect
import collections
import re
import subprocess
import sys

# Same list and matching as check_no_heap.cmake: a plain name, or a function of that name.
FORBIDDEN = ("malloc", "calloc", "realloc", "free", "operator new", "operator delete",
             "__cxa_throw", "__cxa_allocate_exception", "__cxa_begin_catch", "posix_memalign",
             "aligned_alloc")
EXCEPTIONS = ("__cxa_throw", "__cxa_allocate_exception", "__cxa_begin_catch")
DRIVERS = ("general_matrix_matrix_product", "general_matrix_matrix_triangular_product",
           "product_triangular_matrix_matrix", "triangular_solve_matrix",
           "product_selfadjoint_matrix")
# Template functions are printed with their return type, hence the optional prefix.
WRAPPER = re.compile(r"^(?:void\*? )?Eigen::internal::(?:handmade_aligned_malloc\(|handmade_aligned_free\("
                     r"|aligned_malloc\(|aligned_free\(|throw_std_bad_alloc\(|conditional_aligned_malloc<"
                     r"|conditional_aligned_free<|aligned_stack_memory_handler<.*>::~aligned_stack_memory_handler\()")
DRIVER = re.compile(r"^Eigen::internal::(%s)<" % "|".join(DRIVERS))

FUNC = re.compile(r"^([0-9a-f]+) <(.*)>:$")
RELOC = re.compile(r"^\s+[0-9a-f]+: R_\w+\s+(.*?)([+-]0x[0-9a-f]+)?$")
INSN = re.compile(r"^\s+([0-9a-f]+):\s")
OPERATOR = re.compile(r"operator(?:<<=?|>>=?|<=>|<=|>=|->\*?|<|>)")
TARGET = re.compile(r"\s[0-9a-f]+ <(.*)>\)?$")  # direct branch/call: "call   10 <helper(int)>"


def forbidden(symbol, names=FORBIDDEN):
    return any(symbol == n or symbol.startswith(n + "(") or symbol.startswith(n + "[](") for n in names)


def driver_name(name):
    """'general_matrix_matrix_product::run' if name is that driver's run (any clone), else None."""
    m = DRIVER.match(name)
    if not m:
        return None
    depth, i = 1, m.end()
    while i < len(name) and depth:  # skip the template arguments, which may nest
        depth += {"<": 1, ">": -1}.get(name[i], 0)
        i += 1
    return m.group(1) + "::run" if name.startswith("::run(", i) else None


def run(cmd):
    try:
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    except OSError as err:
        proc = subprocess.CompletedProcess(cmd, 1, "", str(err))
    if proc.returncode != 0:
        print("check_no_heap.py: %s failed: %s" % (" ".join(cmd), proc.stderr.strip()), file=sys.stderr)
        sys.exit(2)
    return proc.stdout


def parse_disassembly(text):
    """Returns (edges, starts): edges maps (object, function) to raw references
    (object, symbol-or-section, addend), resolved once every definition is known;
    starts maps (object, code section) to its [(address, function)]."""
    edges = collections.defaultdict(list)
    starts = collections.defaultdict(list)
    obj = sec = node = pending = None
    bias = 0
    for line in text.splitlines():
        reloc = RELOC.match(line)
        if pending and not reloc:  # the previous instruction's printed target stands
            edges[node].append(pending)
            pending = None
        if "     file format " in line:
            obj, _, fmt = line.partition(":     file format ")
            # x86 PC-relative fields count from the next instruction, so the addend of a
            # section-relative call is target-4; aarch64 addends are exact, ARM (REL) shows none.
            bias = 4 if ("x86-64" in fmt or "i386" in fmt) else 0
        elif line.startswith("Disassembly of section "):
            sec = line[len("Disassembly of section "):-1]
            node = (obj, "<code at the start of %s>" % sec)  # owns anything before the first symbol
        elif FUNC.match(line):
            addr, name = FUNC.match(line).groups()
            node = (obj, name)
            starts[(obj, sec)].append((int(addr, 16), name))
            edges[node]
        elif reloc:
            # A relocated instruction's printed target is a placeholder; the relocation is the truth.
            symbol, addend = reloc.groups()
            edges[node].append((obj, symbol, int(addend, 16) + bias if addend else 0))
            pending = None
        elif INSN.match(line):
            m = TARGET.search(line)
            # Unrelocated branches stay inside the section; "<f+0x1c>" is a jump within a function.
            if m and not re.search(r"[+-]0x[0-9a-f]+$", m.group(1)):
                pending = (obj, m.group(1), 0)
    if pending:
        edges[node].append(pending)
    return edges, starts


def build_graph(edges, starts):
    defined = collections.defaultdict(set)  # function -> objects defining it
    for obj, name in edges:
        defined[name].add(obj)
    for key in starts:
        starts[key].sort()
    sections = {(obj, sec) for obj, sec in starts}
    graph = {}
    for src, refs in edges.items():
        out = set()
        for obj, symbol, addend in refs:
            if forbidden(symbol):
                out.add(("", symbol))
            elif (obj, symbol) in sections:  # "R_X86_64_PC32 .text+0x4e0c": a local function
                funcs = starts[(obj, symbol)]
                i = bisect.bisect_right(funcs, (addend, "\uffff")) - 1
                if i >= 0:
                    out.add((obj, funcs[i][1]))
            elif obj in defined.get(symbol, ()):  # a static or local copy wins over other objects
                out.add((obj, symbol))
            else:  # weak/COMDAT or defined in another member: any copy may be the one linked
                out.update((o, symbol) for o in defined.get(symbol, ()))
        out.discard(src)
        graph[src] = out
    return graph


def offenders(graph, targets, boundary):
    """Breadth-first search backwards from the forbidden symbols. Returns {function: next hop}
    for every function that reaches one; functions for which boundary() is true are reported
    but not searched through (their callers do not reach the heap through them)."""
    callers = collections.defaultdict(set)
    for src, outs in graph.items():
        for dst in outs:
            callers[dst].add(src)
    nxt, queue = {}, collections.deque(("", t) for t in targets)
    while queue:
        node = queue.popleft()
        if node[0] and boundary(node[1]):
            continue
        for caller in sorted(callers[node]):
            if caller not in nxt and caller[0]:
                nxt[caller] = node
                queue.append(caller)
    return nxt


def shorten(name, keep=1):
    """Elides template arguments nested deeper than keep levels: Eigen names run to kilobytes."""
    out, depth, i = [], 0, 0
    while i < len(name):
        op = OPERATOR.match(name, i)
        if op:  # operator< and friends are not brackets
            out.append(op.group() if depth <= keep else "")
            i = op.end()
            continue
        ch = name[i]
        depth += ch == "<"
        if depth <= keep or (depth == keep + 1 and ch in "<>"):
            out.append("<..." if ch == "<" and depth == keep + 1 else ch)
        depth -= ch == ">"
        i += 1
    return "".join(out)


def path(node, nxt):
    hops = [node[1]]
    while node[0]:
        node = nxt[node]
        hops.append(node[1])
    return "  " + " -> ".join(map(shorten, hops))


def data_references(text, code_sections, symbols):
    """Forbidden symbols referenced from non-code sections (e.g. a function pointer table)."""
    found, obj, sec = [], None, None
    for line in text.splitlines():
        if "     file format " in line:
            obj = line.partition(":")[0]
        elif line.startswith("RELOCATION RECORDS FOR ["):
            sec = line[len("RELOCATION RECORDS FOR ["):-2]
        elif (obj, sec) not in code_sections:
            fields = line.split(None, 2)
            if len(fields) == 3 and fields[1].startswith("R_"):
                symbol = re.sub(r"[+-]0x[0-9a-f]+$", "", fields[2])
                if symbol in symbols:
                    found.append("  <data in %s:%s> -> %s" % (obj, sec, symbol))
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nm", default="nm")
    ap.add_argument("--objdump", default="objdump")
    ap.add_argument("archive")
    args = ap.parse_args()

    symbols = []
    for line in run([args.nm, "-C", "-u", args.archive]).splitlines():
        symbol = re.sub(r"^U +", "", line.strip())
        if forbidden(symbol) and symbol not in symbols:
            symbols.append(symbol)
    if not symbols:
        print("no-heap check passed: %s" % args.archive)
        return 0

    edges, starts = parse_disassembly(run([args.objdump, "-dr", "-C", "--no-show-raw-insn", args.archive]))
    graph = build_graph(edges, starts)
    heap = [s for s in symbols if not forbidden(s, EXCEPTIONS)]
    allowed = lambda name: bool(WRAPPER.match(name) or driver_name(name))
    via_heap = offenders(graph, heap, driver_name)
    via_throw = offenders(graph, [s for s in symbols if s not in heap], lambda name: False)

    failures = [path(n, via_heap) for n in sorted(via_heap) if not allowed(n[1])]
    failures += [path(n, via_throw) for n in sorted(via_throw)]
    # objdump -d shows code only; a forbidden symbol referenced from data would otherwise pass.
    in_data = data_references(run([args.objdump, "-r", "-C", args.archive]), set(starts), set(symbols))
    in_code = {dst[1] for outs in graph.values() for dst in outs if not dst[0]}
    failures += in_data + ["  <no reference found> -> %s" % s for s in symbols
                           if s not in in_code and not any(line.endswith("> -> " + s) for line in in_data)]
    if failures:
        print("lib/ must not use the heap or exceptions; %s references: %s" % (args.archive, ", ".join(symbols)))
        print("\n".join(failures))
        return 1
    sites = sum(1 for refs in edges.values() for r in refs if forbidden(r[1]))
    drivers = sorted({driver_name(n[1]) for n in via_heap if driver_name(n[1])})
    print("no-heap check passed: %s (%d heap references, all inside Eigen's level-3 blocking fallback: %s)"
          % (args.archive, sites, ", ".join(drivers)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
