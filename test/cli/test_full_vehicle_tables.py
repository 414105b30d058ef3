"""doc/full_vehicle.md's tables are what `python -m panhard_ros.cli.full_vehicle` prints."""

from pathlib import Path

from panhard_ros.cli import full_vehicle

DOC = (Path(__file__).resolve().parents[2] / 'doc' / 'full_vehicle.md').read_text()


def test_the_docs_tables_are_the_commands_output(capsys):
    assert full_vehicle.main([]) == 0
    printed = capsys.readouterr().out
    for name in full_vehicle.TABLES:
        block = printed.split(f'<!-- {name} -->\n', 1)[1].split('\n\n<!--', 1)[0].strip()
        assert f'<!-- {name} -->\n{block}' in DOC, name
