"""Registers and local memory per GPU thread of floewarp's kernels, measured without a GPU.

Warp's bundled NVRTC compiles a kernel module for an H100 (sm_90) to a cubin, as it would on the
GPU machine; the cubin's ELF records, per kernel, the registers per thread the compiler gave it
(EIATTR_REGCOUNT, in the ``.nv.info`` section) and its stack frame per thread (EIATTR_FRAME_SIZE:
local memory for spilled values and arrays indexed at run time, in bytes). These are the figures
Nsight Compute reports as "Registers Per Thread" and, through the frame, what lives in local
memory; the occupancy they allow follows from the H100's 65 536 registers per SM.

    python studies/cubin_registers.py                      # both kernel modules, this checkout
    python studies/cubin_registers.py --module two_disk    # one module
    python studies/cubin_registers.py --module two_disk --ptxas PATH/TO/ptxas   # and the spill bytes

Needs no GPU and no CUDA toolkit: only warp-lang's NVRTC (``wp.compile_aot_module``). A Warp build
without NVRTC stops with its error.

With ``--ptxas``, the module is also compiled to PTX and assembled by that ptxas with ``-v``, which
reports per kernel the bytes of spill stores and spill loads in its code (how many spill
instructions the register allocator wrote, each counted once, not how often they run: a figure to
compare two versions of a kernel by, which Nsight Compute's dynamic spill requests then confirm on
a GPU). pip's ``nvidia-cuda-nvcc-cu12`` wheel carries a ptxas (``nvidia/cuda_nvcc/bin/ptxas``
inside it; ``pip download --no-deps nvidia-cuda-nvcc-cu12`` and unzip). A ptxas older than the PTX
NVRTC writes (warp-lang 1.20 writes PTX ISA 9.4, CUDA 12.9's ptxas reads 8.8) is given the PTX with
its version line lowered to the ptxas's own: the kernels use nothing newer, and ptxas refuses the
file if they do.
"""

from __future__ import annotations

import argparse
import importlib
import json
import re
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import warp as wp

ROOT = Path(__file__).resolve().parents[1]

#: EIATTR record ids of the cubin's ``.nv.info`` sections (CUDA's ELF attributes).
EIATTR_FRAME_SIZE = 0x11
EIATTR_MAX_STACK_SIZE = 0x12
EIATTR_REGCOUNT = 0x2F
#: The H100's register file per SM, and the most threads an SM holds.
REGISTERS_PER_SM = 65536
MAX_THREADS_PER_SM = 2048


def elf_sections(data: bytes) -> list[dict]:
    """The section headers of a 64-bit little-endian ELF file: name, offset, size, info."""
    if data[:4] != b"\x7fELF" or data[4] != 2:
        raise ValueError("not a 64-bit ELF file (a cubin)")
    (table_offset,) = struct.unpack_from("<Q", data, 0x28)
    entry_size, count, names_index = struct.unpack_from("<HHH", data, 0x3A)
    sections = []
    for k in range(count):
        name, _type, _flags, _addr, offset, size, _link, info, _align, _entsize = struct.unpack_from(
            "<IIQQQQIIQQ", data, table_offset + k * entry_size)
        sections.append({"name_offset": name, "offset": offset, "size": size, "info": info})
    names = sections[names_index]
    for section in sections:
        start = names["offset"] + section["name_offset"]
        section["name"] = data[start:data.index(b"\0", start)].decode()
    return sections


def nv_info_records(blob: bytes):
    """(attribute, value bytes) of each record of an ``.nv.info`` section."""
    position = 0
    while position + 2 <= len(blob):
        form, attribute = blob[position], blob[position + 1]
        if form == 4:  # EIFMT_SVAL: a 2-byte size, then the value
            (size,) = struct.unpack_from("<H", blob, position + 2)
            yield attribute, blob[position + 4:position + 4 + size]
            position += 4 + size
        elif form in (2, 3):  # EIFMT_BVAL, EIFMT_HVAL: the value in the record's two bytes
            yield attribute, blob[position + 2:position + 4]
            position += 4
        else:  # EIFMT_NVAL: no value
            position += 2


def kernel_resources(cubin: Path) -> dict:
    """{kernel name: {"registers", "frame_bytes", "stack_bytes"}} of a cubin. The ``.text.<kernel>``
    section's info field is the kernel's symbol index, which the ``.nv.info`` records name."""
    data = cubin.read_bytes()
    sections = elf_sections(data)
    symbols = {s["info"]: s["name"][len(".text."):] for s in sections if s["name"].startswith(".text.")}
    found = {name: {} for name in symbols.values()}
    fields = {EIATTR_REGCOUNT: "registers", EIATTR_FRAME_SIZE: "frame_bytes", EIATTR_MAX_STACK_SIZE: "stack_bytes"}
    for section in sections:
        if section["name"] != ".nv.info":
            continue
        blob = data[section["offset"]:section["offset"] + section["size"]]
        for attribute, value in nv_info_records(blob):
            if attribute in fields and len(value) == 8:
                symbol, amount = struct.unpack("<II", value)
                if symbol in symbols:
                    found[symbols[symbol]][fields[attribute]] = amount
    return found


def occupancy(registers: int, block: int = 256) -> float:
    """Theoretical occupancy [-] of an H100 SM for ``registers`` per thread in blocks of ``block``
    (registers are allocated per warp in units of 256, so per thread in units of 8)."""
    per_thread = -(-max(registers, 1) // 8) * 8
    blocks = REGISTERS_PER_SM // (per_thread * block)
    return min(blocks * block, MAX_THREADS_PER_SM) / MAX_THREADS_PER_SM


def ptxas_spills(module, arch: int, ptxas: Path) -> dict:
    """{kernel name: {"spill_store_bytes", "spill_load_bytes", "ptxas_registers", "ptxas_frame_bytes"}}
    from ``ptxas -v`` on the module's PTX (NVRTC's, with its .version line lowered to what this
    ptxas reads where it is older)."""
    folder = Path(tempfile.mkdtemp(prefix="floewarp-ptx-"))
    (ptx,) = wp.compile_aot_module(module, arch=arch, use_ptx=True, module_dir=folder)
    text = Path(ptx).read_text()
    source = folder / "module.ptx"

    def assemble(ptx_text):
        source.write_text(ptx_text)
        return subprocess.run([str(ptxas), f"-arch=sm_{arch}", "-v", "-o", str(folder / "module.cubin"), str(source)],
                              capture_output=True, text=True)

    done = assemble(text)
    # An older ptxas names the newest PTX ISA it reads: "Unsupported .version 9.4; current version is '8.8'".
    older = re.search(r"Unsupported \.version [\d.]+; current version is '([\d.]+)'", done.stderr)
    if done.returncode != 0 and older:
        done = assemble(re.sub(r"^\.version [\d.]+", f".version {older.group(1)}", text, count=1, flags=re.MULTILINE))
    if done.returncode != 0:
        raise SystemExit(f"ptxas failed: {done.stderr.strip()[-2000:]}")
    found, current = {}, None
    for line in done.stderr.splitlines():
        name = re.search(r"Function properties for (\S+)", line)
        if name:
            current = found.setdefault(name.group(1), {})
        spills = re.search(r"(\d+) bytes stack frame, (\d+) bytes spill stores, (\d+) bytes spill loads", line)
        if spills and current is not None:
            current.update(ptxas_frame_bytes=int(spills.group(1)), spill_store_bytes=int(spills.group(2)),
                           spill_load_bytes=int(spills.group(3)))
        registers = re.search(r"Used (\d+) registers", line)
        if registers and current is not None:
            current["ptxas_registers"] = int(registers.group(1))
    return found


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--module", nargs="*", default=["two_disk", "chain"], help="kernel modules (default: both)")
    parser.add_argument("--arch", type=int, default=90, help="SM architecture (default: 90, the H100)")
    parser.add_argument("--out", type=Path, default=ROOT / "floewarp-output" / "cubin_registers.json")
    parser.add_argument("--ptxas", type=Path, help="a ptxas to count each kernel's spill stores and loads with")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/cubin_registers.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    wp.config.quiet = True
    wp.init()
    record = {}
    for name in args.module:
        module = importlib.import_module(f"floewarp.kernels.{name}")
        (cubin,) = wp.compile_aot_module(module, arch=args.arch, use_ptx=False)
        spills = ptxas_spills(module, args.arch, args.ptxas) if args.ptxas else {}
        for kernel, resources in sorted(kernel_resources(Path(cubin)).items()):
            short = kernel.split("_cuda_kernel")[0].rsplit("_", 1)[0]
            resources["occupancy_256"] = occupancy(resources.get("registers", 0))
            resources.update(spills.get(kernel, {}))
            record[f"{name}.{short}"] = resources
            spilled = (f", spill stores {resources['spill_store_bytes']} B, loads {resources['spill_load_bytes']} B"
                       if "spill_store_bytes" in resources else "")
            print(f"{name}.{short:28s} {resources.get('registers', '?'):>4} registers, stack frame "
                  f"{resources.get('frame_bytes', 0):>6} B per thread, theoretical occupancy "
                  f"{resources['occupancy_256']:.1%} (blocks of 256){spilled}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(record, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
