"""SFMC over HTTPS: the server's certificate checked against the system's CAs or `ca_file`'s, never skipped."""
from __future__ import annotations

import logging

import pytest
import trustme

from engine.dockserver import sfmc as sfmc_module
from engine.dockserver.base import DockserverError
from engine.dockserver.sfmc import SfmcDockserver
from engine.dockserver.sfmc_settings import SfmcConfig
from tests.sfmc_server import StandIn

GLIDER = "unit_1033"


@pytest.fixture
def https_server(tmp_path, monkeypatch, make_sfmc):
    ca = trustme.CA()
    cert = ca.issue_cert("127.0.0.1")
    chain, key, ca_pem = tmp_path / "chain.pem", tmp_path / "key.pem", tmp_path / "ca.pem"
    cert.private_key_and_cert_chain_pem.write_to_path(str(chain))
    cert.private_key_pem.write_to_path(str(key))
    ca.cert_pem.write_to_path(str(ca_pem))
    server = StandIn(tmp_path / "sfmc", tls=(chain, key, ca_pem))
    monkeypatch.setenv("SFMC_CLIENT_ID", server.client_id)
    monkeypatch.setenv("SFMC_SECRET", server.secret)
    server.glider(GLIDER)
    yield server, ca_pem
    server.stop()


def config(server, **changes) -> SfmcConfig:
    return SfmcConfig(url=server.url, client_id_env="SFMC_CLIENT_ID", secret_env="SFMC_SECRET", timeout_s=5,
                      **changes)


def test_https_with_the_configured_ca(https_server, caplog):
    server, ca_pem = https_server
    (server.root / GLIDER / "logs" / f"{GLIDER}_20250126T072155_network_net_0.log").write_bytes(b"x\r\n")
    ds = SfmcDockserver(config(server, ca_file=ca_pem), GLIDER)
    try:
        assert len(ds.list_logs()) == 1
    finally:
        ds.close()
    assert not [r for r in caplog.records if "plain http" in r.getMessage()]


def test_a_certificate_no_trusted_ca_signed_is_refused_in_one_line(https_server):
    server, _ = https_server
    with pytest.raises(DockserverError) as err:
        SfmcDockserver(config(server), GLIDER)       # the system's CAs do not know the test CA
    text = str(err.value)
    assert "certificate is not trusted" in text and "dockserver.sfmc.ca_file" in text and "\n" not in text
    assert server.count("", "POST signin") == 0       # the secret was never sent


def test_an_unreadable_ca_file_is_named(https_server, tmp_path):
    server, _ = https_server
    with pytest.raises(DockserverError) as err:
        SfmcDockserver(config(server, ca_file=tmp_path / "missing.pem"), GLIDER)
    assert f"cannot read CA file {tmp_path / 'missing.pem'}" in str(err.value)


def test_plain_http_to_this_machine_is_warned_about_once(tmp_path, make_sfmc, caplog):
    server = make_sfmc(tmp_path / "plain")
    server.glider(GLIDER)
    sfmc_module._WARNED_HTTP.discard(server.url)
    with caplog.at_level(logging.WARNING, logger="genios.engine"):
        for _ in range(3):
            SfmcDockserver(config(server), GLIDER).close()
    assert len([r for r in caplog.records if "plain http" in r.getMessage()]) == 1
