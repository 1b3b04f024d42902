"""Import rules of docs/architecture.md, checked by scanning the source."""

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "slinav_opt"


def _imports(module: str) -> set[str]:
    tree = ast.parse((PKG / f"{module}.py").read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            if node.module:
                names.add(node.module.split(".")[0])
            else:
                names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("slinav_opt"):
            names.add(node.module.split(".")[1] if "." in node.module else "")
        elif isinstance(node, ast.Import):
            names.update(a.name.split(".")[1] for a in node.names if a.name.startswith("slinav_opt."))
    return names


def _modules():
    return [p.stem for p in PKG.glob("*.py") if p.stem != "__init__"]


def test_models_never_read_files_or_config():
    for mod in ("forces", "tracking", "dynamics", "chain", "algebra", "frames", "constants"):
        if not (PKG / f"{mod}.py").exists():
            continue
        src = (PKG / f"{mod}.py").read_text()
        assert "config" not in _imports(mod), mod
        for bad in ("open(", "yaml", "read_text", "np.load"):
            assert bad not in src, (mod, bad)


def test_batch_and_kalman_are_independent():
    assert "kalman" not in _imports("batch") if (PKG / "batch.py").exists() else True
    assert "batch" not in _imports("kalman") if (PKG / "kalman.py").exists() else True


def test_only_cli_imports_cli_and_report():
    for mod in _modules():
        if mod in ("cli", "commands"):
            continue
        assert "cli" not in _imports(mod), mod
        assert "report" not in _imports(mod), mod


def test_only_config_reads_yaml():
    for mod in _modules():
        if mod == "config":
            continue
        assert "yaml" not in _imports_any(mod), mod


def _imports_any(module: str) -> set[str]:
    tree = ast.parse((PKG / f"{module}.py").read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names
