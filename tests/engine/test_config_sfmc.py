"""`dockserver.sfmc`: the SFMC web API backend's settings, read as the engine reads them."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from engine.config import load_config
from engine.dockserver.base import DockserverError
from engine.errors import ConfigError

GLIDER = {"name": "usf-sam", "mission": {"type": "virtual_mooring", "target": [31.3, -80.1333]}}
GOOD = {"url": "https://sfmc.example.org/sfmc/api/", "client_id_env": "SFMC_ID", "secret_file": "keys/sfmc.secret"}


def write(tmp_path: Path, dockserver: dict) -> Path:
    path = tmp_path / "genios.yaml"
    path.write_text(yaml.safe_dump({"gliders": [dict(GLIDER, dockserver=dockserver)]}, sort_keys=False))
    return path


def test_sfmc_settings_with_their_defaults(tmp_path):
    d = load_config(write(tmp_path, {"sfmc": GOOD})).gliders[0].dockserver
    assert d.path is None and d.ssh is None
    assert d.sfmc.url == "https://sfmc.example.org/sfmc/api"
    assert d.sfmc.secret_file == tmp_path / "keys" / "sfmc.secret"      # from the file's folder
    assert d.sfmc.timeout_s == 15 and d.sfmc.ca_file is None and d.sfmc.where == "SFMC sfmc.example.org"


@pytest.mark.parametrize("change, message", [
    ({"url": "http://sfmc.example.org/sfmc/api"},
     "gliders[0].dockserver.sfmc.url: 'http://sfmc.example.org/sfmc/api': plain http sends the secret"),
    ({"url": "ftp://x/sfmc/api"}, "gliders[0].dockserver.sfmc.url: 'ftp://x/sfmc/api' must be https://HOST/sfmc/api"),
    ({"url": "https://me:pw@x/sfmc/api"}, "no query, fragment or user name"),
    ({"client_id_file": "id.txt"}, "gliders[0].dockserver.sfmc.client_id_env: give exactly one of client_id_env "
                                   "and client_id_file"),
    ({"secret_file": None}, "gliders[0].dockserver.sfmc.secret_env: give exactly one of secret_env and secret_file"),
    ({"secret": "hunter2"}, "gliders[0].dockserver.sfmc.secret: unknown setting"),
    ({"timeout_s": 0.5}, "gliders[0].dockserver.sfmc.timeout_s: must be >= 1, got 0.5"),
])
def test_bad_sfmc_settings_are_one_line_each(tmp_path, change, message):
    sfmc = {k: v for k, v in {**GOOD, **change}.items() if v is not None}
    with pytest.raises(ConfigError) as err:
        load_config(write(tmp_path, {"sfmc": sfmc}))
    assert message in str(err.value), str(err.value)
    assert "hunter2" not in str(err.value)
    assert all(line.startswith(str(tmp_path)) for line in str(err.value).splitlines())


def test_plain_http_to_this_machine_is_allowed(tmp_path):
    d = load_config(write(tmp_path, {"sfmc": {**GOOD, "url": "http://127.0.0.1:8080/sfmc/api"}})).gliders[0].dockserver
    assert d.sfmc.plain_http


def test_sfmc_with_a_path_or_ssh_is_refused(tmp_path):
    with pytest.raises(ConfigError) as err:
        load_config(write(tmp_path, {"sfmc": GOOD, "path": "/x"}))
    assert "gliders[0].dockserver.path: not used with sfmc" in str(err.value)


def test_no_path_and_no_sfmc_is_refused(tmp_path):
    with pytest.raises(ConfigError) as err:
        load_config(write(tmp_path, {}))
    assert "gliders[0].dockserver.path: missing (required)" in str(err.value)


def test_a_secret_file_is_read_when_signing_in_and_never_shown(tmp_path):
    d = load_config(write(tmp_path, {"sfmc": GOOD})).gliders[0].dockserver.sfmc
    with pytest.raises(DockserverError) as err:
        d.secret()
    assert f"file {tmp_path / 'keys' / 'sfmc.secret'} does not exist (dockserver.sfmc.secret_file)" in str(err.value)
    (tmp_path / "keys").mkdir()
    (tmp_path / "keys" / "sfmc.secret").write_text("hunter2\n")
    secret = d.secret()
    assert secret.reveal() == "hunter2" and "hunter2" not in f"{secret} {secret!r} {[secret]}"
    (tmp_path / "keys" / "sfmc.secret").write_text("two\nlines\n")
    with pytest.raises(DockserverError) as err:
        d.secret()
    assert "must hold the secret alone, on one line" in str(err.value) and "two" not in str(err.value)


def test_a_replay_of_an_sfmc_glider_runs_on_a_folder_of_its_own_never_the_real_sfmc(tmp_path):
    from engine.replay.run import prepare
    from engine.run.loop import dockserver_for

    config = load_config(write(tmp_path, {"sfmc": GOOD}))
    g = prepare(config, "usf-sam", tmp_path / "work").gliders[0]
    assert g.dockserver.sfmc is None and g.mode == "dry_run"
    ds = dockserver_for(g)
    assert ds.location == str(tmp_path / "work" / "dockserver" / "usf-sam")
