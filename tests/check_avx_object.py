"""The AVX build of the law (src/control/law_avx.cpp) may use AVX only in its own code.

Every function the object file defines outside the namespace multilift::detail::quads
(where only law_avx.cpp defines anything) may be defined by other files too, as inline
functions and templates of the standard library, Eigen and multilift are: the linker
keeps one copy, perhaps this one, for every caller, including code that runs on CPUs
without AVX. So those functions must be plain x86-64 code: no VEX-encoded instruction
(mnemonics v..., registers ymm). The exceptions are the entry points make_quad_kernel_on_avx,
called only after the CPU is checked, and make_quad_kernel, which checks it.

Usage: check_avx_object.py OBJECT...  (the objects of the library; law_avx's is picked)
"""
import re
import subprocess
import sys

ENTRY_POINTS = ("multilift::detail::make_quad_kernel_on_avx(",)


def functions(obj):
    """(demangled name, instructions) per function of the object's code."""
    text = subprocess.run(["objdump", "-d", "-C", "--no-show-raw-insn", obj], check=True,
                          capture_output=True, text=True).stdout
    name, body = None, []
    for line in text.splitlines():
        head = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
        if head:
            if name is not None:
                yield name, body
            name, body = head.group(1), []
        elif name is not None and re.match(r"^\s+[0-9a-f]+:\t", line):
            body.append(line.split("\t", 1)[1].strip())
    if name is not None:
        yield name, body


def uses_avx(instruction):
    return bool(re.match(r"v[a-z0-9]+\b", instruction)) or "%ymm" in instruction


def main(objects):
    law = [o for o in objects if o.endswith("law_avx.cpp.o")]
    if len(law) != 1:
        print(f"expected one law_avx.cpp.o among {len(objects)} objects, found {len(law)}")
        return 1
    own = checked = 0
    bad = []
    for name, body in functions(law[0]):
        if "multilift::detail::quads::" in name or name.startswith(ENTRY_POINTS):
            own += any(uses_avx(i) for i in body)
            continue
        checked += 1
        avx = [i for i in body if uses_avx(i)]
        if avx:
            bad.append(f"{name}: {avx[0]}")
    for b in bad:
        print("AVX outside the law's namespace:", b)
    print(f"{checked} shared functions checked, {len(bad)} with AVX; "
          f"{own} of the law's own functions use AVX")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
