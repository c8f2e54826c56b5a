"""A batch of files re-timed on a Dask cluster, one task per file, with the
outputs ``gltf-pace reparam SRC... --out-dir DIR`` writes, byte for byte.

    python -m gltf_pace.distributed SRC... --out-dir DIR [--scheduler ADDR | --workers N] [reparam options]

or from Python ``reparam_many(sources, out_dir, client=None, **options)``.

Folders are walked and mirrored as the command line does. Sources and the
output folder may be fsspec URLs (``s3://``, ``gs://``, ``file://``) when
fsspec and its backend are installed on the client and the workers. Each
task saves into a private staging folder and moves the files into place
(resources first, the .gltf or .glb last, each by an atomic rename or one
object upload), so a task that runs again after its worker was lost never
leaves a half file and writes the same bytes. A file that fails is
reported with its error and the others go on; the exit status follows the
command line: 0 all done, 1 a file failed (or, with --fail-on-miss, a
channel missed a target), 2 a usage error.
"""

import argparse
import json
import os
import posixpath
import shutil
import sys
import uuid
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple
from urllib.parse import unquote

from . import _native
from ._options import _pairs
from ._errors import UsageError

__all__ = ["reparam_many", "main"]

#: the marker of the folders and temporary objects a batch stages in
_STAGE = ".gltf-pace-stage-"


def _is_url(path: str) -> bool:
    return "://" in path


def _is_gltf(name: str) -> bool:
    return name.lower().endswith((".gltf", ".glb"))


# ---------------------------------------------------------------- planning


def _plan_urls(
    sources: Sequence[str], out_dir: str
) -> Tuple[List[Tuple[str, str]], List[str]]:
    """The jobs for fsspec URLs, as the command line plans local paths:
    folders walked (files in the order of their relative paths), each
    output at its relative path under ``out_dir``."""
    import fsspec

    jobs: List[Tuple[str, str]] = []
    notes: List[str] = []
    out = out_dir.rstrip("/")
    for src in sources:
        fs, root = fsspec.core.url_to_fs(src)
        if fs.isdir(root):
            root = root.rstrip("/")
            found = sorted(
                posixpath.relpath(p, root) for p in fs.find(root) if not fs.isdir(p)
            )
            files = [r for r in found if _is_gltf(r)]
            if not files:
                raise UsageError(f"{src}: no .gltf or .glb file in it or in its subfolders")
            if len(found) > len(files):
                notes.append(
                    f"{src}: {len(found) - len(files)} file(s) that are not .gltf or .glb passed over"
                )
            base = src.rstrip("/")
            jobs.extend((f"{base}/{r}", f"{out}/{r}") for r in files)
        else:
            if not fs.exists(root):
                raise UsageError(f"{src}: no such file or folder")
            jobs.append((src, f"{out}/{posixpath.basename(root)}"))
    seen: Dict[str, str] = {}
    for i, o in jobs:
        if not _is_gltf(o):
            raise UsageError(f"{o}: an output must end in .gltf or .glb")
        if o in seen:
            raise UsageError(f"{seen[o]} and {i} would both write {o}")
        if o == i:
            raise UsageError(f"{o} is an input; writing over it needs --in-place")
        seen[o] = i
    return jobs, notes


def _plan(
    sources: Sequence[str], out_dir: str, external: bool
) -> Tuple[List[Tuple[str, str]], List[str]]:
    if any(s == "-" for s in sources):
        raise UsageError("standard input (-) cannot be sent to a cluster; give files")
    if _is_url(out_dir) or any(_is_url(s) for s in sources):
        return _plan_urls(sources, out_dir)
    return _native.plan(list(sources), out_dir, external)


# ------------------------------------------------------------- on a worker


def _stage_dir(folder: str, batch: str) -> str:
    path = os.path.join(folder, f"{_STAGE}{batch}-{uuid.uuid4().hex[:8]}")
    os.makedirs(path)
    return path


def _staged_files(stage: str, main: str) -> List[str]:
    """Every file under ``stage`` relative to it, ``main`` last."""
    found = []
    for dirpath, _, names in os.walk(stage):
        for n in names:
            found.append(os.path.relpath(os.path.join(dirpath, n), stage))
    found.sort(key=lambda r: (r == main, r))
    return found


def _same_bytes(a: str, b: str) -> bool:
    if os.path.getsize(a) != os.path.getsize(b):
        return False
    with open(a, "rb") as fa, open(b, "rb") as fb:
        while True:
            x, y = fa.read(1 << 20), fb.read(1 << 20)
            if x != y:
                return False
            if not x:
                return True


def _job(spec: Dict[str, Any], save_to: str, **given: Any) -> Tuple[Tuple[str, str, List[List[Optional[str]]]], bool]:
    """The command line's code on the job of ``spec``, its output saved to
    ``save_to``, on one thread: the entry (JSON text), the summary lines
    and the file's node and animation names, and whether the file was
    done."""
    entry, summary, _, names = _native.run_job(
        spec["input"],
        save_to,
        spec["pairs"],
        embed=spec["embed"],
        external=spec["external"],
        single=spec["single"],
        threads=1,
        **given,
    )
    return (entry, summary, [list(n) for n in names]), json.loads(entry)["status"] == "ok"


def _run_local(spec: Dict[str, Any]) -> Tuple[str, str, List[List[Optional[str]]]]:
    """One job with local paths: saved by the command line's code into a
    fresh staging folder beside the output, then moved into place. Where
    the output's place holds other files of the same names (an earlier
    run's, not this batch's), the job saves in place instead, as the
    command line does (new names for taken .bin files)."""
    output = spec["output"]
    folder = os.path.dirname(output) or "."
    main = os.path.basename(output)
    stage = _stage_dir(folder, spec["batch"])
    try:
        out, ok = _job(spec, os.path.join(stage, main), named=output)
        if not ok:
            return out
        files = _staged_files(stage, main)
        clash = any(
            os.path.lexists(os.path.join(folder, r))
            and not _same_bytes(os.path.join(stage, r), os.path.join(folder, r))
            for r in files
        )
        if clash:
            out, _ = _job(spec, output)
            return out
        for r in files:
            target = os.path.join(folder, r)
            os.makedirs(os.path.dirname(target) or ".", exist_ok=True)
            os.replace(os.path.join(stage, r), target)
        return out
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _resource_uris(data: bytes) -> List[str]:
    """The relative URIs (percent-decoded) of a glTF's buffers and
    images, from its JSON or its GLB's JSON chunk."""
    text = data
    if data[:4] == b"glTF" and len(data) >= 20:
        length = int.from_bytes(data[12:16], "little")
        text = data[20 : 20 + length]
    try:
        doc = json.loads(text)
    except ValueError:
        return []
    uris = []
    for key in ("buffers", "images"):
        items = doc.get(key) if isinstance(doc, dict) else None
        for item in items if isinstance(items, list) else []:
            uri = item.get("uri") if isinstance(item, dict) else None
            if isinstance(uri, str) and not uri.startswith("data:") and ":" not in uri.split("/")[0]:
                rel = posixpath.normpath(unquote(uri))
                if not rel.startswith(("../", "/")) and rel not in ("..", "."):
                    uris.append(rel)
    return uris


def _run_url(spec: Dict[str, Any]) -> Tuple[str, str, List[List[Optional[str]]]]:
    """One job with fsspec URLs: the input and the resources it names are
    fetched into a local folder, the job saved into another, and each file
    uploaded under a temporary name and moved into place, resources first."""
    import tempfile

    import fsspec

    fs_in, path_in = fsspec.core.url_to_fs(spec["input"])
    fs_out, path_out = fsspec.core.url_to_fs(spec["output"])
    with tempfile.TemporaryDirectory(prefix="gltf-pace-") as tmp:
        data = fs_in.cat_file(path_in)
        base = os.path.join(tmp, "in")
        os.makedirs(base)
        here = posixpath.dirname(path_in)
        for rel in _resource_uris(data):
            local = os.path.join(base, *rel.split("/"))
            os.makedirs(os.path.dirname(local), exist_ok=True)
            try:
                fs_in.get_file(posixpath.join(here, rel), local)
            except (OSError, ValueError):
                pass  # the job names what it cannot read
        stage = os.path.join(tmp, "out")
        os.makedirs(stage)
        main = posixpath.basename(path_out)
        out, ok = _job(spec, os.path.join(stage, main), named=spec["output"], data=data, base=base)
        if not ok:
            return out
        folder = posixpath.dirname(path_out)
        for r in _staged_files(stage, main):
            target = posixpath.join(folder, *r.split(os.sep))
            temp = posixpath.join(
                posixpath.dirname(target),
                f"{_STAGE}{spec['batch']}-{uuid.uuid4().hex[:8]}.tmp",
            )
            fs_out.makedirs(posixpath.dirname(target), exist_ok=True)
            fs_out.put_file(os.path.join(stage, r), temp)
            fs_out.mv(temp, target)
    return out


def _task(spec: Dict[str, Any]) -> Tuple[str, str, List[List[Optional[str]]]]:
    """A Dask task: one file; returns its ``--report`` entry (JSON text),
    summary lines, and node and animation names. Errors of the input are in the entry, not raised."""
    if _is_url(spec["input"]) or _is_url(spec["output"]):
        return _run_url(spec)
    return _run_local(spec)


# ------------------------------------------------------------- the driver


def _local_cluster(workers: int) -> Tuple[Any, Any]:
    """A LocalCluster of ``workers`` processes, one thread each, listening
    on 127.0.0.1 only (its HTTP server on a free port, no dashboard), and
    its client. The workers keep glibc's own malloc thresholds: Dask's
    MALLOC_TRIM_THRESHOLD_ of 64 KiB makes a task a third slower here (every
    large buffer mapped and unmapped anew)."""
    import dask
    from distributed import Client, LocalCluster

    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}):
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
        )
    return cluster, Client(cluster)


def _failed_entry(spec: Dict[str, Any], error: BaseException) -> Dict[str, Any]:
    """The entry of a file whose task itself failed (after its retries)."""
    return {
        "input": spec["input"],
        "output": None,
        "status": "error",
        "error": f"{spec['input']}: the task failed: {type(error).__name__}: {error}",
        "warnings": [],
        "faults": 0,
        "unmatched": [],
        "channels": [],
    }


def _remove_staging(outputs: Iterable[str], batch: str) -> None:
    """Removes what tasks of this batch lost with their worker left
    behind: staging folders and temporary objects."""
    folders = sorted({posixpath.dirname(o) if _is_url(o) else os.path.dirname(o) or "." for o in outputs})
    for folder in folders:
        marker = f"{_STAGE}{batch}-"
        if _is_url(folder):
            import fsspec

            fs, path = fsspec.core.url_to_fs(folder)
            try:
                for p in fs.glob(posixpath.join(path, marker + "*")):
                    fs.rm(p, recursive=True)
            except OSError:
                pass
            continue
        try:
            names = os.listdir(folder)
        except OSError:
            continue
        for n in names:
            if n.startswith(marker):
                shutil.rmtree(os.path.join(folder, n), ignore_errors=True)


def _verdict(
    entries: List[Dict[str, Any]],
    names: List[List[List[Optional[str]]]],
    pairs: Any,
    fail_on_miss: bool,
) -> Tuple[int, List[str]]:
    """The exit status and error lines, by the command line's rules
    (``names``: each entry's node and animation names)."""
    lines = []
    failed = sum(1 for e in entries if e["status"] == "error")
    refused = any(e["status"] == "usage" for e in entries)
    for e in entries:
        if e.get("error"):
            lines.append(f"error: {e['error']}")
    done = [(e["unmatched"], n[0], n[1]) for e, n in zip(entries, names) if not e.get("error")]
    if len(entries) > 1 and done:
        for line in _native.matched_nowhere(pairs, done):
            refused = True
            lines.append(f"error: {line}")
    missed = sum(
        1
        for e in entries
        for c in e["channels"]
        if c["status"] == "retimed" and c["missed"]
    )
    if fail_on_miss and missed:
        lines.append(
            f"error: {missed} re-timed channel(s) miss a target (--fail-on-miss; -v or --report says which)"
        )
    if refused:
        return 2, lines
    if failed or (fail_on_miss and missed):
        return 1, lines
    return 0, lines


def _as_list(value: Any) -> List[str]:
    if value is None or value is False:
        return []
    if isinstance(value, (list, tuple)):
        return [str(v) for v in value]
    return [str(value)]


def reparam_many(
    sources: Sequence[Any],
    out_dir: Any,
    client: Any = None,
    *,
    workers: Optional[int] = None,
    retries: int = 2,
    embed: bool = False,
    external: bool = False,
    fail_on_miss: bool = False,
    verbose: bool = False,
    quiet: bool = True,
    progress: Optional[bool] = None,
    **options: Any,
) -> Dict[str, Any]:
    """Re-times ``sources`` (files and folders, local paths or fsspec
    URLs) into ``out_dir`` on a Dask cluster, one task per file, as
    ``gltf-pace reparam SOURCES --out-dir OUT_DIR`` does.

    Args:
        sources: files and folders; folders are walked and mirrored.
        out_dir: the output folder (a path or an fsspec URL).
        client: a ``distributed.Client``; None starts a LocalCluster of
            ``workers`` processes (default: one per core), one thread each,
            on 127.0.0.1, closed at the end.
        retries: times a task that raised is run again (a task whose
            worker is lost is run again by the scheduler in any case).
        embed, external: where .gltf outputs keep their buffers, as the
            command line's --embed and --external (default: as the input).
        fail_on_miss: exit status 1 when a re-timed channel misses a
            target.
        verbose: print each file's summary line as it is done.
        quiet: print no notes (default; the module's command line prints
            them as gltf-pace does).
        progress: show Dask's progress bar (default: on a terminal, unless
            verbose or quiet).
        **options: the ``gltf-pace reparam`` options, as for
            ``gltf_pace.reparam``.

    Returns:
        The ``--report`` JSON as a dict (``schema``, ``files`` in the order
        of the jobs, ``failed``) with ``exit_status`` (0, 1 or 2),
        ``notes`` (what the walk passed over) and ``errors`` (the lines
        the command line prints to standard error).

    Raises:
        UsageError: bad options or outputs, before any task is sent.
    """
    pairs = _pairs(options)
    _native.check_options(pairs)
    if embed and external:
        raise UsageError("--embed and --external exclude each other")
    if isinstance(sources, (str, os.PathLike)):
        sources = [sources]
    srcs = [os.fspath(s) for s in sources]
    out = os.fspath(out_dir)
    if not srcs:
        raise UsageError("give at least one input")
    jobs, notes = _plan(srcs, out, not embed)
    if not quiet:
        for n in notes:
            print(f"note: {n}")
    batch = uuid.uuid4().hex[:12]
    specs = [
        {
            "input": i,
            "output": o,
            "pairs": pairs,
            "embed": embed,
            "external": external,
            "single": len(jobs) == 1,
            "batch": batch,
        }
        for i, o in jobs
    ]
    own = None
    if client is None:
        own = _local_cluster(workers or os.cpu_count() or 1)
        client = own[1]
    try:
        entries, names = _run(client, specs, retries, verbose, quiet, progress)
    finally:
        if own is not None:
            own[1].close()
            own[0].close()
        _remove_staging((o for _, o in jobs), batch)
    status, lines = _verdict(entries, names, pairs, fail_on_miss)
    return {
        "schema": _native.report_schema(),
        "files": entries,
        "failed": sum(1 for e in entries if e["status"] == "error"),
        "exit_status": status,
        "notes": notes,
        "errors": lines,
    }


def _run(
    client: Any,
    specs: List[Dict[str, Any]],
    retries: int,
    verbose: bool,
    quiet: bool,
    progress: Optional[bool],
) -> Tuple[List[Dict[str, Any]], List[List[List[Optional[str]]]]]:
    """Submits one task per spec and collects the entries, and the names
    in each file, in spec order."""
    from distributed import as_completed

    keys = [f"gltf-pace-{s['batch']}-{i}" for i, s in enumerate(specs)]
    futures = client.map(_task, specs, key=keys, retries=retries, pure=False)
    index = {f.key: i for i, f in enumerate(futures)}
    if progress is None:
        progress = sys.stderr.isatty() and not verbose and not quiet
    if progress:
        from distributed import progress as bar

        bar(futures)
    entries: List[Optional[Dict[str, Any]]] = [None] * len(specs)
    names: List[List[List[Optional[str]]]] = [[[], []] for _ in specs]
    for future in as_completed(futures):
        i = index[future.key]
        try:
            text, summary, names[i] = future.result()
            entry = json.loads(text)
        except Exception as e:  # the task itself failed, after its retries
            entry, summary = _failed_entry(specs[i], e), ""
        entries[i] = entry
        if verbose and not quiet and entry["status"] == "ok":
            print(summary, flush=True)
    return [e for e in entries if e is not None], names


# ---------------------------------------------------------- command line


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m gltf_pace.distributed",
        allow_abbrev=False,
        description="Re-time glTF files on a Dask cluster, one task per file, "
        "writing what `gltf-pace reparam SRC... --out-dir DIR` writes.",
    )
    p.add_argument("sources", nargs="+", metavar="SRC", help="files or folders (paths or fsspec URLs)")
    p.add_argument("--out-dir", required=True, metavar="DIR", help="output folder (a path or an fsspec URL)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDR", help="a running Dask scheduler (tcp://HOST:8786)")
    where.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes of a LocalCluster on this machine, one thread each [default: one per core]",
    )
    p.add_argument("--retries", type=int, default=2, metavar="N", help="runs again of a task that raised [default: 2]")
    p.add_argument("--report", metavar="FILE.json", help="write the JSON report here")
    p.add_argument("--embed", action="store_true", help="buffers of .gltf outputs in data: URIs")
    p.add_argument("--external", action="store_true", help="buffers of .gltf outputs in .bin files")
    p.add_argument("--fail-on-miss", action="store_true", help="exit 1 when a re-timed channel misses a target")
    p.add_argument("-v", "--verbose", action="store_true", help="one line per file as it is done")
    p.add_argument("-q", "--quiet", action="store_true", help="print only errors")
    opts = p.add_argument_group("reparam options (as gltf-pace reparam)")
    for name, long, value, repeated, described in _native.option_flags():
        text = described.replace("%", "%%")  # argparse formats help with %
        if value is None:
            opts.add_argument(f"--{long}", dest=name, action="store_true", help=text)
        elif repeated:
            opts.add_argument(f"--{long}", dest=name, action="append", metavar=value, help=text)
        else:
            opts.add_argument(f"--{long}", dest=name, metavar=value, help=text)
    return p


def _check_report(path: str) -> None:
    """Creates the report's folder and checks a file can be written there."""
    import tempfile

    folder = os.path.dirname(path) or "."
    try:
        os.makedirs(folder, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError as e:
        raise UsageError(f"--report: cannot write in {folder}: {e.strerror}") from e


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m gltf_pace.distributed``; returns the exit status."""
    args = _parser().parse_args(argv)
    names = [f[0] for f in _native.option_flags()]
    options = {n: getattr(args, n) for n in names}
    client = None
    try:
        if args.report:
            _check_report(args.report)
        if args.scheduler:
            from distributed import Client

            client = Client(args.scheduler)
        summary = reparam_many(
            args.sources,
            args.out_dir,
            client,
            workers=args.workers,
            retries=args.retries,
            embed=args.embed,
            external=args.external,
            fail_on_miss=args.fail_on_miss,
            verbose=args.verbose,
            quiet=args.quiet,
            **options,
        )
    except UsageError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    finally:
        if client is not None:
            client.close()
    for line in summary["errors"]:
        print(line, file=sys.stderr)
    if not args.quiet:
        done = sum(1 for e in summary["files"] if e["status"] == "ok")
        print(f"{len(summary['files'])} files into {args.out_dir}: {done} done, {summary['failed']} failed")
    if args.report:
        report = {k: summary[k] for k in ("schema", "files", "failed")}
        with open(args.report, "w", encoding="utf-8") as f:
            f.write(json.dumps(report, indent=2) + "\n")
    return int(summary["exit_status"])


if __name__ == "__main__":
    from gltf_pace.distributed import main as _main

    sys.exit(_main())
