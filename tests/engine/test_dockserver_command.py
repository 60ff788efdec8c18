"""`genios dockserver check`: what a pilot runs before trusting a deployment, over SSH and on a local folder."""
from __future__ import annotations

import os
import subprocess

import pytest

from engine.cli import main


def check(site, capsys) -> tuple[int, str]:
    status = main(["dockserver", "check", "--config", str(site.config)])
    out, err = capsys.readouterr()
    return status, out + err


def passed_with_two_logs(site, real_logs, capsys) -> str:
    """The check's output on the site with two real logs in logs/, the check passed (exit status 0)."""
    site.drop_log(real_logs[0])
    site.drop_log(real_logs[1])
    status, out = check(site, capsys)
    assert status == 0, out
    return out


def ssh_site(site, server, **ssh):
    site.write_config(dockserver={"path": str(site.ds), "ssh": server.settings(timeout_s=3, **ssh)})


def test_all_well_over_ssh(site, real_logs, make_sshd, capsys):
    server = make_sshd()
    ssh_site(site, server)
    out = passed_with_two_logs(site, real_logs, capsys)
    lines = out.splitlines()
    assert lines[0] == f"unit_1033: {server.user}@127.0.0.1:{server.port}:{site.ds}/unit_1033"
    assert f"host key ssh-ed25519 SHA256:" in out and f"pinned in {server.known_hosts}" in out
    assert "logs: 2 files, newest unit_1033_" in out
    assert ".genios-staging: a file written, read back and removed" in out
    assert "to-glider: a staged file can be renamed into it" in out
    assert lines[-1] == "all well: 1 glider checked"
    glider = site.ds / "unit_1033"
    assert os.listdir(glider / "to-glider") == [] and os.listdir(glider / ".genios-staging") == []


def test_a_changed_host_key_fails_the_check(site, make_sshd, capsys):
    server = make_sshd()
    ssh_site(site, server)
    server.restart_with_new_host_key()
    status, out = check(site, capsys)
    assert status == 1
    assert "FAILED" in out and "host key has CHANGED" in out
    assert out.splitlines()[-1] == "problems with 1 of 1 glider: unit_1033"


def test_a_read_only_to_glider_fails_the_check(site, make_sshd, capsys):
    server = make_sshd()
    ssh_site(site, server)
    to_glider = site.ds / "unit_1033" / "to-glider"
    if os.geteuid() == 0:     # root ignores chmod: a read-only bind mount is what stops it
        subprocess.run(["mount", "--bind", str(to_glider), str(to_glider)], check=True)
        subprocess.run(["mount", "-o", "remount,bind,ro", str(to_glider)], check=True)
    else:
        to_glider.chmod(0o555)
    try:
        status, out = check(site, capsys)
    finally:
        if os.geteuid() == 0:
            subprocess.run(["umount", str(to_glider)], check=True)
        else:
            to_glider.chmod(0o755)
    assert status == 1
    assert "ok      .genios-staging: a file written" in out
    assert "FAILED  to-glider is not writable" in out and "create a folder in" in out


def test_a_local_folder_is_checked_the_same_way(site, real_logs, capsys):
    site.write_config()
    site.drop_log(real_logs[0])
    status, out = check(site, capsys)
    assert status == 0, out
    assert "(a folder on this machine)" in out and "logs: 1 file, newest" in out
    assert os.listdir(site.ds / "unit_1033" / "to-glider") == []


def test_a_missing_glider_folder_fails_with_its_name(site, capsys):
    site.write_config(name="ghost")
    status, out = check(site, capsys)
    assert status == 1 and "dockserver has no folder for glider ghost" in out


def test_a_bad_configuration_is_exit_status_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("gliders:\n  - name: g\n    dockserver: {path: relative, ssh: {host: h, user: u, key_file: k, "
                   "known_hosts: kh}}\n    mission: {type: virtual_mooring, target: [1, 2]}\n")
    status = main(["dockserver", "check", "--config", str(bad)])
    err = capsys.readouterr().err
    assert status == 2
    assert "gliders[0].dockserver.path: 'relative' must be an absolute path on the dockserver" in err


def sfmc_site(site, server, **sfmc):
    site.write_config(dockserver={"sfmc": {"url": server.url, "client_id_env": "SFMC_CLIENT_ID",
                                           "secret_env": "SFMC_SECRET", "timeout_s": 10, **sfmc}})


def test_all_well_through_sfmc(site, real_logs, make_sfmc, capsys):
    server = make_sfmc(site.ds)
    sfmc_site(site, server)
    out = passed_with_two_logs(site, real_logs, capsys)
    lines = out.splitlines()
    assert lines[0] == f"unit_1033: {server.url} (SFMC's web API)"
    assert "signed in and found glider unit_1033" in out and "state disconnected" in out
    assert "WARNING plain http" in out
    assert "archive: 0 files" in out and "logs: 2 files, newest unit_1033_" in out
    assert "from-glider/genios-check.probe: a file written, read back and removed" in out
    assert "to-glider: a dot file uploaded, read back and deleted" in out
    assert "all well: 1 glider checked" in lines      # (the engine's plain-http warning may follow, on stderr)
    assert os.listdir(site.ds / "unit_1033" / "to-glider") == []
    assert server.secret not in out


def test_sfmc_with_wrong_credentials_fails_the_check_in_one_line(site, make_sfmc, capsys, monkeypatch):
    server = make_sfmc(site.ds)
    sfmc_site(site, server)
    monkeypatch.setenv("SFMC_SECRET", "wrong")
    status, out = check(site, capsys)
    assert status == 1
    [failed] = [line for line in out.splitlines() if "FAILED" in line]
    assert "refused the client id and secret (401)" in failed


def test_sfmc_does_not_probe_to_glider_while_the_glider_is_connected(site, make_sfmc, capsys):
    server = make_sfmc(site.ds)
    sfmc_site(site, server)
    server.control(state={"unit_1033": "connected"})
    status, out = check(site, capsys)
    assert status == 1
    assert "FAILED  to-glider is not writable" in out and "while glider unit_1033 is connected" in out
    assert server.count("unit_1033", "PUT to-glider") == 0
