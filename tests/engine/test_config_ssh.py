"""`dockserver.ssh`: the SFTP backend's settings, read as the engine reads them."""
from __future__ import annotations

from pathlib import Path, PurePosixPath

import pytest
import yaml

from engine.config import load_config
from engine.errors import ConfigError

GLIDER = {"name": "usf-sam", "mission": {"type": "virtual_mooring", "target": [31.3, -80.1333]}}


def write(tmp_path: Path, dockserver: dict) -> Path:
    path = tmp_path / "genios.yaml"
    path.write_text(yaml.safe_dump({"gliders": [dict(GLIDER, dockserver=dockserver)]}, sort_keys=False))
    return path


def test_ssh_settings_with_their_defaults(tmp_path):
    config = load_config(write(tmp_path, {
        "path": "/var/opt/sfmc-dockserver/stations/default/gliders",
        "ssh": {"host": "dockserver.example.org", "user": "genios", "key_file": "keys/genios_ed25519",
                "known_hosts": "keys/known_hosts"}}))
    d = config.gliders[0].dockserver
    assert d.path == PurePosixPath("/var/opt/sfmc-dockserver/stations/default/gliders")
    assert d.ssh.host == "dockserver.example.org" and d.ssh.port == 22 and d.ssh.user == "genios"
    assert d.ssh.key_file == tmp_path / "keys" / "genios_ed25519"       # local files: from the file's folder
    assert d.ssh.known_hosts == tmp_path / "keys" / "known_hosts"
    assert d.ssh.timeout_s == 15 and d.ssh.reconnect_max_s == 10
    assert d.ssh.where == "genios@dockserver.example.org"


def test_a_path_alone_stays_a_local_folder(tmp_path):
    d = load_config(write(tmp_path, {"path": "ds"})).gliders[0].dockserver
    assert d.ssh is None and d.path == tmp_path / "ds"


@pytest.mark.parametrize("ssh, path, message", [
    ({"host": "h", "user": "u", "key_file": "k", "known_hosts": "kh"}, "gliders",
     "gliders[0].dockserver.path: 'gliders' must be an absolute path on the dockserver when ssh is set"),
    ({"host": "h", "user": "u", "key_file": "k", "known_hosts": "kh", "port": 0}, "/g",
     "gliders[0].dockserver.ssh.port: must be >= 1, got 0"),
    ({"host": "h", "user": "u", "key_file": "k", "known_hosts": "kh", "timeout_s": 0.1}, "/g",
     "gliders[0].dockserver.ssh.timeout_s: must be >= 1, got 0.1"),
    ({"host": "h", "user": "u", "key_file": "k"}, "/g", "gliders[0].dockserver.ssh.known_hosts: missing (required)"),
    ({"host": "h", "user": "u", "key_file": "k", "known_hosts": "kh", "password": "x"}, "/g",
     "gliders[0].dockserver.ssh.password: unknown setting"),
])
def test_bad_ssh_settings_are_one_line_each(tmp_path, ssh, path, message):
    with pytest.raises(ConfigError) as err:
        load_config(write(tmp_path, {"path": path, "ssh": ssh}))
    assert message in str(err.value), str(err.value)
