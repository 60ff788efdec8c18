"""The channels against real receivers: SMTP with STARTTLS and a login, an HTTP webhook, a command.

And the dispatcher: retries with backoff until delivered or given up, every attempt in
the journal, a dead channel never holding up another.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

import pytest

from engine.alerts.alert import Alert
from engine.alerts.channels import DeliveryError
from engine.alerts.delivery import Dispatcher, Retry
from engine.settings.alerts import AlertSettings
from engine.errors import ConfigError
from engine.journal.store import Journal
from engine.schema import check
from tests.alerts.conftest import SMTP_PASSWORD, WAIT_S, wait_until

UTC = timezone.utc
T = datetime(2023, 3, 10, 8, 52, tzinfo=UTC)
ALERT = Alert(17, "overdue", "usf-sam", T, "raised",
              "usf-sam is overdue: no surfacing since the fix at 2023-03-10 00:00Z (31.3000 -80.1333)")


def channels(*specs, **over):
    settings = check(AlertSettings, {"channels": list(specs), **over}, context={"base_dir": Path.cwd()})
    return settings.build().channels


def test_email_goes_through_starttls_with_the_password_from_a_file(smtp_server):
    [mail] = channels(smtp_server.channel())
    receipt = mail.send(ALERT)
    assert receipt == f"accepted by 127.0.0.1:{smtp_server.port}"
    [m] = smtp_server.mails
    assert smtp_server.logins == ["genios"]                  # auth happened, and only after STARTTLS (required)
    assert m.recipients == ["pilot@example.org"] and m.sender == "genios@example.org"
    assert m.message["Subject"] == "GENIoS usf-sam: overdue"
    assert m.message["X-GENIoS-Alert-Id"] == "17"
    assert m.message.get_body(("plain",)).get_content().replace("\r\n", "\n").startswith(ALERT.text + "\n\n{")
    assert m.alert == {"id": 17, "kind": "overdue", "glider": "usf-sam", "time": "2023-03-10T08:52:00Z",
                       "state": "raised", "text": ALERT.text}


def test_email_password_from_the_environment(smtp_server, monkeypatch):
    monkeypatch.setenv("GENIOS_TEST_SMTP_PASSWORD", SMTP_PASSWORD)
    spec = smtp_server.channel(password_file=None, password_env="GENIOS_TEST_SMTP_PASSWORD")
    del spec["password_file"]
    [mail] = channels(spec)
    mail.send(ALERT)
    assert len(smtp_server.mails) == 1


def test_a_wrong_password_is_one_line_that_never_shows_it(smtp_server, tmp_path):
    wrong = tmp_path / "wrong"
    wrong.write_text("hunter2\n")
    [mail] = channels(smtp_server.channel(password_file=str(wrong)))
    with pytest.raises(DeliveryError) as err:
        mail.send(ALERT)
    assert str(err.value) == f"127.0.0.1:{smtp_server.port}: login as genios refused (535)"
    assert "hunter2" not in str(err.value) and smtp_server.mails == []


def test_an_untrusted_server_certificate_is_refused(smtp_server):
    [mail] = channels(smtp_server.channel(ca_file=None))       # the system's CAs do not know the test CA
    with pytest.raises(DeliveryError, match="TLS failed: CERTIFICATE_VERIFY_FAILED"):
        mail.send(ALERT)
    assert smtp_server.mails == []


def test_secrets_never_go_in_the_configuration():
    with pytest.raises(ConfigError) as err:
        channels({"type": "email", "to": ["a@b.org"], "from_address": "g@b.org", "host": "smtp", "username": "u",
                  "password": "hunter2"})
    assert str(err.value) == ("channels[0].password: a password never goes in the configuration file (it is copied, "
                              "backed up and shown): name a file with password_file, or a variable with password_env")
    with pytest.raises(ConfigError, match="with a username, give exactly one of password_file or password_env"):
        channels({"type": "email", "to": ["a@b.org"], "from_address": "g@b.org", "host": "smtp", "username": "u"})
    with pytest.raises(ConfigError, match="would send the password unencrypted"):
        channels({"type": "email", "to": ["a@b.org"], "from_address": "g@b.org", "host": "smtp", "username": "u",
                  "password_env": "X", "security": "none"})
    with pytest.raises(ConfigError, match="give exactly one of url, url_env or url_file"):
        channels({"type": "webhook"})


def test_a_missing_password_file_is_known_before_sending(tmp_path, smtp_server):
    [mail] = channels(smtp_server.channel(password_file=str(tmp_path / "nope")))
    assert mail.problem() == f"cannot read the SMTP password file {tmp_path / 'nope'}: No such file or directory"
    with pytest.raises(DeliveryError, match="cannot read the SMTP password file"):
        mail.send(ALERT)


def test_webhook_posts_the_alert_json(webhook_server):
    [hook] = channels(webhook_server.channel())
    assert hook.send(ALERT) == f"HTTP 200 from 127.0.0.1:{webhook_server.httpd.server_address[1]}"
    [post] = webhook_server.posts
    assert post.path == "/hooks/genios-secret-token" and post.body == ALERT.to_json()


def test_webhook_errors_name_the_host_never_the_secret_path(webhook_server, monkeypatch):
    monkeypatch.setenv("GENIOS_TEST_HOOK", webhook_server.url)
    [hook] = channels({"type": "webhook", "url_env": "GENIOS_TEST_HOOK"})
    webhook_server.fail_next(1)
    with pytest.raises(DeliveryError) as err:
        hook.send(ALERT)
    assert str(err.value) == f"127.0.0.1:{webhook_server.httpd.server_address[1]}: HTTP 500 Internal Server Error"
    assert "secret" not in str(err.value) and "secret" not in hook.describe()
    monkeypatch.delenv("GENIOS_TEST_HOOK")
    with pytest.raises(DeliveryError, match="the environment variable GENIOS_TEST_HOOK holding the webhook URL is not set"):
        hook.send(ALERT)


def test_a_command_gets_the_alert_json_on_its_standard_input(tmp_path):
    out = tmp_path / "paged.json"
    script = f"import sys; open({str(out)!r}, 'w').write(sys.stdin.read())"
    [cmd] = channels({"type": "command", "run": [sys.executable, "-c", script]})
    assert cmd.send(ALERT) == f"{sys.executable} exited 0"
    assert json.loads(out.read_text()) == ALERT.to_json()


def test_a_failing_hanging_or_missing_command_is_one_line(tmp_path):
    [fails] = channels({"type": "command", "run": [sys.executable, "-c", "import sys; sys.exit('pager down')"]})
    with pytest.raises(DeliveryError, match="exited with status 1: pager down"):
        fails.send(ALERT)
    [hangs] = channels({"type": "command", "timeout_s": 0.5,
                        "run": [sys.executable, "-c", "import subprocess, sys; subprocess.run(['sleep', '60'])"]})
    started = time.monotonic()
    with pytest.raises(DeliveryError, match="did not finish within 0.5 s"):
        hangs.send(ALERT)
    assert time.monotonic() - started < WAIT_S                 # the sleeping grandchild was killed with it
    [missing] = channels({"type": "command", "run": [str(tmp_path / "no-such-pager")]})
    with pytest.raises(DeliveryError, match="no such program"):
        missing.send(ALERT)


MEASURED_SEND = """
import sys
from datetime import datetime, timezone
from engine.alerts.alert import Alert
from engine.alerts.channels import CommandChannel, DeliveryError
alert = Alert(1, "overdue", "usf-sam", datetime.now(timezone.utc), "raised", "overdue")
try:
    print(CommandChannel("pager", frozenset({"overdue"}), 120.0, tuple(sys.argv[1:])).send(alert))
except DeliveryError as exc:
    print(exc)
# The sender's peak resident memory in MB: VmHWM belongs to this program alone (ru_maxrss would
# still count the pytest process this one was forked from).
print(next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmHWM:")) // 1024)
"""


def test_a_command_that_floods_stderr_costs_the_engine_no_memory_and_says_its_first_words(tmp_path):
    flood = "yes 'pager down' | head -c 300000000 >&2; exit 3"      # 300 MB on stderr, then a failure
    done = subprocess.run([sys.executable, "-c", MEASURED_SEND, "sh", "-c", flood], capture_output=True, text=True,
                          timeout=300, cwd=Path(__file__).resolve().parents[2])
    said, peak_mb = done.stdout.splitlines()
    assert said.startswith("sh exited with status 3: pager down pager down") and said.endswith("...")
    assert len(said) < 400
    assert int(peak_mb) < 150, f"the sender peaked at {peak_mb} MB"     # not the 300 MB the command wrote


def test_a_child_that_outlives_the_command_holding_stderr_does_not_keep_the_delivery_pending(tmp_path):
    pid_file = tmp_path / "child.pid"
    # The command exits at once and well; the child it leaves has a session of its own and keeps stderr open.
    script = f"setsid sleep 300 & echo $! > {pid_file}; echo paged >&2; exit 0"
    [cmd] = channels({"type": "command", "name": "pager", "run": ["sh", "-c", script], "timeout_s": 20})
    journal, alert = journal_with_alert(tmp_path, [cmd.name])
    try:
        dispatched(cmd, journal, alert, Retry(8, 0.1, 0.4))     # not still pending while the child lives
        assert deliveries(journal, alert.id) == {"pager": ("delivered", 1, None)}
    finally:
        wait_until(pid_file.exists, what="the child's pid file")
        pid = int(pid_file.read_text() or 0)
        if pid:
            os.kill(pid, signal.SIGKILL)


# ---------------------------------------------------------------------------- the dispatcher


def journal_with_alert(tmp_path, names) -> tuple[Journal, Alert]:
    journal = Journal(tmp_path / "state" / "journal.sqlite")
    alert_id = journal.record_alert("usf-sam", "overdue", "overdue", "7", "raised", ALERT.text, T, {}, names)
    return journal, Alert(alert_id, ALERT.kind, ALERT.glider, ALERT.time, ALERT.state, ALERT.text)


def dispatched(channel, journal, alert, retry: Retry) -> int:
    """`alert` sent on `channel` alone until its attempts end, each journaled: how many were recorded."""
    dispatcher = Dispatcher([channel], clock=lambda: T, retry=retry)
    try:
        dispatcher.submit(alert, [channel.name])
        assert dispatcher.wait(WAIT_S), "the delivery was still pending"
        return dispatcher.record_results(journal)
    finally:
        dispatcher.close()


def deliveries(journal, alert_id) -> dict:
    [row] = [a for a in journal.alerts() if a["id"] == alert_id]
    return {d["channel"]: (d["state"], d["attempts"], d["last_error"]) for d in row["deliveries"]}


def test_a_failed_delivery_is_retried_with_backoff_and_journaled(tmp_path, webhook_server):
    [hook] = channels(webhook_server.channel(), retry_first_s=0.1, retry_max_s=0.4)
    journal, alert = journal_with_alert(tmp_path, [hook.name])
    webhook_server.fail_next(3)
    assert dispatched(hook, journal, alert, Retry(8, 0.1, 0.4)) == 4    # every attempt's outcome, journaled by the caller
    assert webhook_server.refused == 3 and len(webhook_server.posts) == 1     # delivered once, on the 4th attempt
    assert deliveries(journal, alert.id) == {"team chat": ("delivered", 4, None)}
    assert Retry(8, 30, 900).delay_s(1) == 30 and Retry(8, 30, 900).delay_s(3) == 120
    assert Retry(8, 30, 900).delay_s(7) == 900


def test_a_delivery_is_given_up_after_its_attempts_and_says_why(tmp_path, webhook_server):
    [hook] = channels(webhook_server.channel())
    journal, alert = journal_with_alert(tmp_path, [hook.name])
    webhook_server.fail_next(100)
    dispatched(hook, journal, alert, Retry(3, 0.05, 0.05))
    state, attempts, error = deliveries(journal, alert.id)["team chat"]
    assert (state, attempts) == ("failed", 3) and error.endswith("HTTP 500 Internal Server Error")
    assert webhook_server.posts == []


def test_a_dead_mail_server_holds_up_neither_the_caller_nor_the_webhook(tmp_path, webhook_server, black_hole):
    dead = {"type": "email", "name": "dead mail", "host": "127.0.0.1", "port": black_hole.port, "security": "none",
            "to": ["p@example.org"], "from_address": "g@example.org", "timeout_s": 30}
    mail, hook = channels(dead, webhook_server.channel())
    journal, alert = journal_with_alert(tmp_path, [mail.name, hook.name])
    dispatcher = Dispatcher([mail, hook], clock=lambda: T, retry=Retry(3, 1, 1))
    try:
        dispatcher.submit(alert, [mail.name, hook.name])     # returns at once: the sending is the workers'
        wait_until(lambda: dispatcher.record_results(journal) or deliveries(journal, alert.id)["team chat"][0]
                   == "delivered", what="the webhook delivery")
        wait_until(lambda: black_hole.holding == 1, what="the mail connection")
        # The webhook went through while the mail server still had the connection and answered nothing.
        assert black_hole.holding == 1 and deliveries(journal, alert.id)["dead mail"] == ("pending", 0, None)
        assert deliveries(journal, alert.id)["team chat"] == ("delivered", 1, None)
        assert len(webhook_server.posts) == 1
    finally:
        black_hole.close()
        dispatcher.close()
