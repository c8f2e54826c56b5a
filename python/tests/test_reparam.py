"""`gltf_pace.reparam`, `inspect` and `eases` against the command-line tool:
the same GLB bytes, report entries, JSON and messages, on the fixtures, the
real corpus and generated assets."""

import json
import shutil
from pathlib import Path
from typing import Dict, List

import pytest

import gltf_pace
from conftest import (
    corpus_files,
    fixture_files,
    flags,
    read_tree,
    run_cli,
    without,
)


def cli_glb(cli: Path, src: Path, out: Path, options: Dict[str, object]) -> "tuple[bytes, dict]":
    """What `gltf-pace reparam SRC -o out.glb` writes, and its report entry.
    Where the output needs files beside it (images, further buffers), the
    self-contained GLB `-o -` writes, which `to_bytes` gives."""
    out.mkdir(parents=True)
    report = out.parent / (out.name + ".json")
    run_cli(cli, "reparam", src, "-o", out / "out.glb", "--report", report, "-q", *flags(options))
    entry = json.loads(report.read_text())["files"][0]
    if [p.name for p in out.iterdir()] == ["out.glb"]:
        return (out / "out.glb").read_bytes(), entry
    piped = run_cli(cli, "reparam", src, "-o", "-", "-q", *flags(options))
    return piped.stdout, entry


def check_same(cli: Path, files: List[Path], tmp: Path, options: Dict[str, object]) -> int:
    """Asserts reparam(f, **options) gives the tool's bytes and report
    entry (but `output`, null without a save) for every file; returns how
    many were compared."""
    for i, f in enumerate(files):
        want, entry = cli_glb(cli, f, tmp / f"{i}", options)
        result = gltf_pace.reparam(f, **options)
        got = result.to_bytes()
        assert got == want, f"{f} {options}: {len(got)} bytes, the tool wrote {len(want)}"
        assert without(result.report, "output") == without(entry, "output"), f
        assert result.report["output"] is None
    return len(files)


OPTION_SETS: List[Dict[str, object]] = [
    {},
    {"ease": "ease-in-out", "fps": 60},
    {"emit": "cubic"},
    {"tolerance": "0.1%"},
    {"spline": "linear", "holds": "drop", "siblings": "keep"},
    {"samples": 50, "joints": True, "max_keys": 5000},
    {"speed": 3, "orient": True, "forward": "-Z", "up": "+Y", "bank": 4},
    {"duration": 20, "space": "world", "emit": "cubic"},
    {"target": ["linear-speed=1e-5", "ease-err=1e-2"]},
]


@pytest.mark.parametrize("options", OPTION_SETS, ids=lambda o: ",".join(o) or "defaults")
def test_fixtures_give_the_tools_bytes(cli: Path, tmp_path: Path, options: Dict[str, object]) -> None:
    assert check_same(cli, fixture_files(), tmp_path, options) == 4


def test_corpus_gives_the_tools_bytes(cli: Path, tmp_path: Path) -> None:
    loadable = []
    for f in corpus_files():
        p = run_cli(cli, "reparam", f, "--dry-run", "-q", ok=None)
        if p.returncode == 0:
            loadable.append(f)
        else:
            with pytest.raises(gltf_pace.InputError) as e:
                gltf_pace.reparam(f)
            assert f"error: {e.value}" == p.stderr.decode().strip()
    assert check_same(cli, loadable, tmp_path, {}) >= 10


def test_generated_give_the_tools_bytes(cli: Path, tmp_path: Path, generated: List[Path]) -> None:
    assert check_same(cli, generated, tmp_path / "default", {}) == 50
    # the same through bytes (a self-contained .gltf), under another ease
    for f in generated[:10]:
        piped = run_cli(cli, "reparam", f, "-o", "-", "-q", "--ease", "smoothstep")
        assert gltf_pace.reparam(f.read_bytes(), ease="smoothstep").to_bytes() == piped.stdout


def test_bytes_of_a_glb_and_a_memoryview(cli: Path) -> None:
    src = gltf_pace.reparam(Path(__file__).parents[2] / "fixtures" / "cubic_path.glb")
    data = (Path(__file__).parents[2] / "fixtures" / "cubic_path.glb").read_bytes()
    from_bytes = gltf_pace.reparam(memoryview(data))
    assert from_bytes.to_bytes() == src.to_bytes()
    assert from_bytes.report["input"] == "<bytes>"


def test_save_writes_what_the_tool_writes(cli: Path, tmp_path: Path) -> None:
    for f in fixture_files():
        for name, extra in [("out.glb", []), ("out.gltf", []), ("emb.gltf", ["--embed"]), ("ext.gltf", ["--external"])]:
            a, b = tmp_path / "tool" / f.stem, tmp_path / "py" / f.stem
            a.mkdir(parents=True, exist_ok=True)
            b.mkdir(parents=True, exist_ok=True)
            run_cli(cli, "reparam", f, "-o", a / name, "-q", *extra)
            written = gltf_pace.reparam(f).save(
                b / name, embed="--embed" in extra, external="--external" in extra
            )
            assert Path(written[-1]) == b / name
    assert read_tree(tmp_path / "tool") == read_tree(tmp_path / "py")


def test_save_is_refused_over_the_input_unless_in_place(tmp_path: Path) -> None:
    src = tmp_path / "dolly.gltf"
    shutil.copy(Path(__file__).parents[2] / "fixtures" / "dolly.gltf", src)
    result = gltf_pace.reparam(src)
    with pytest.raises(gltf_pace.InputError) as e:
        result.save(src)
    assert "refusing to overwrite" in str(e.value) and e.value.file == str(src)
    result.save(src, in_place=True)
    assert gltf_pace.inspect(src)["animations"][0]["channels"][0]["keys"] > 5


def test_inspect_equals_inspect_json(cli: Path, generated: List[Path]) -> None:
    files = fixture_files() + corpus_files() + generated[:10]
    failed = 0
    for f in files:
        p = run_cli(cli, "inspect", f, "--json", ok=None)
        if p.returncode != 0:
            failed += 1
            with pytest.raises(gltf_pace.InputError) as e:
                gltf_pace.inspect(f)
            assert f"error: {e.value}" == p.stderr.decode().strip()
            continue
        want = json.loads(p.stdout)
        assert gltf_pace.inspect(f) == want, f
        assert gltf_pace.inspect(str(f)) == want
    assert failed < len(files) // 4
    glb = [f for f in fixture_files() if f.suffix == ".glb"][0]
    from_bytes = gltf_pace.inspect(glb.read_bytes())
    assert from_bytes == dict(gltf_pace.inspect(glb), file="<bytes>")


def test_eases_are_the_tools_list(cli: Path) -> None:
    lines = run_cli(cli, "eases").stdout.decode().splitlines()
    listed = gltf_pace.eases()
    assert [n for n, _ in listed] == [line.split()[0] for line in lines]
    assert all(line.endswith(what) for line, (_, what) in zip(lines, listed))
    assert ("smoothstep", "slow start and finish, fastest at the middle (3t^2 - 2t^3)") in listed


BAD_OPTIONS: List[Dict[str, object]] = [
    {"ease": "ease-in-ot"},
    {"ease": "ease-in-back"},
    {"spline": "centripetl"},
    {"fps": 0},
    {"fps": "abc"},
    {"samples": 1},
    {"fps": 30, "samples": 10},
    {"tolerance": "-1"},
    {"tension": 0.5},
    {"spline": "natural", "bias": 0.2},
    {"emit": "cubc"},
    {"siblings": "both"},
    {"holds": "maybe"},
    {"node": "Camra"},
    {"animation": 7},
    {"arc_length": "exact"},
    {"speed": 3, "duration": 20},
    {"speed": -1},
    {"orient": True, "siblings": "keep"},
    {"orient": True, "forward": "+Q"},
    {"space": "galaxy"},
]


@pytest.mark.parametrize("options", BAD_OPTIONS, ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()))
def test_usage_errors_carry_the_tools_message(cli: Path, tmp_path: Path, options: Dict[str, object]) -> None:
    src = fixture_files()[0]
    p = run_cli(cli, "reparam", src, "-o", tmp_path / "o.glb", *flags(options), ok=None)
    assert p.returncode == 2
    tool = p.stderr.decode().strip().splitlines()[0].removeprefix("error: ")
    with pytest.raises(gltf_pace.UsageError) as e:
        gltf_pace.reparam(src, **options)
    assert isinstance(e.value, ValueError) and isinstance(e.value, gltf_pace.GltfPaceError)
    assert str(e.value) == tool
    assert not (tmp_path / "o.glb").exists()


def test_an_unknown_keyword_names_the_closest() -> None:
    with pytest.raises(gltf_pace.UsageError, match="eas: not an option of reparam; did you mean ease"):
        gltf_pace.reparam(fixture_files()[0], eas="smoothstep")
    with pytest.raises(gltf_pace.UsageError, match="report: not an option"):
        gltf_pace.reparam(fixture_files()[0], report="r.json")


def test_input_errors_name_the_file_and_place(cli: Path, tmp_path: Path) -> None:
    doc = json.loads((Path(__file__).parents[2] / "fixtures" / "embedded.gltf").read_text())
    doc["animations"][0]["samplers"][0]["output"] = 99
    bad = tmp_path / "bad.gltf"
    bad.write_text(json.dumps(doc))
    p = run_cli(cli, "reparam", bad, "-o", tmp_path / "o.glb", "--strict", ok=None)
    assert p.returncode == 1
    with pytest.raises(gltf_pace.InputError) as e:
        gltf_pace.reparam(bad, strict=True)
    assert f"error: {e.value}" == p.stderr.decode().strip()
    assert e.value.file == str(bad)
    assert e.value.place == "animations[0].samplers[0].output"
    # times going back: without --strict the channel is left with a
    # warning, as the tool does
    doc = json.loads((Path(__file__).parents[2] / "fixtures" / "embedded.gltf").read_text())
    doc["animations"][0]["samplers"][0]["input"] = doc["animations"][0]["samplers"][0]["output"]
    bad.write_text(json.dumps(doc))
    p = run_cli(cli, "reparam", bad, "--dry-run", "--report", tmp_path / "r.json", ok=None)
    result = gltf_pace.reparam(bad)
    assert result.report == json.loads((tmp_path / "r.json").read_text())["files"][0]
    assert [c["reason"] for c in result.report["channels"]] == ["fault"] and result.report["warnings"]
    broken = tmp_path / "broken.glb"
    broken.write_bytes(b"glTF\x02\x00\x00\x00")
    with pytest.raises(gltf_pace.InputError) as e:
        gltf_pace.reparam(broken)
    assert e.value.file == str(broken) and e.value.place is None
    with pytest.raises(gltf_pace.InputError):
        gltf_pace.reparam(b"{}garbage")
    with pytest.raises(TypeError):
        gltf_pace.reparam(42)  # type: ignore[arg-type]


def test_errors_survive_pickling() -> None:
    import pickle

    e = gltf_pace.InputError("f.glb: animations[0]: bad", "f.glb", "animations[0]")
    again = pickle.loads(pickle.dumps(e))
    assert (str(again), again.file, again.place) == (str(e), "f.glb", "animations[0]")
