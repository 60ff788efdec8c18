"""The `alerts:` section: who is called, through what, and when the glider or the engine needs a pilot.

    alerts:
      channels:                          # any number, each with the kinds it takes
        - {type: email, to: [pilot@example.org], from_address: genios@example.org,
           host: smtp.example.org, username: genios, password_file: /etc/genios/smtp-password}
        - {type: webhook, url_env: GENIOS_CHAT_WEBHOOK, kinds: [overdue, abort, engine]}
        - {type: command, run: [/usr/local/bin/page-oncall, --team, gliders]}
      reminder_min: 120
      overdue: {margin_min: 60}
      ...

Secrets never go in the file (it is copied, backed up and shown in reviews): an SMTP
password comes from `password_file` or `password_env`, a webhook URL that carries a
token from `url_env` or `url_file`, read when a message is sent. `build()` makes the
runtime objects: `AlertConfig` with its channels (engine.alerts.channels) and the
thresholds (`AlertRules`, read by engine.alerts.conditions).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Annotated, Any, Literal, Mapping, get_args

from pydantic import Field, PlainValidator, model_validator

from engine.schema import (
    ConfigPath, DocType, Flag, Number, SchemaModel, Text, Whole, cross_checked, cross_checks, describe, problem, tagged_union,
)

AlertKind = Literal["overdue", "abort", "health", "engine", "off_mission", "implausible"]
KINDS = get_args(AlertKind)   # the one list of what calls a pilot (engine.alerts.alert names each)

_ENV_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _env_name(value: Any) -> str:
    if not isinstance(value, str) or not _ENV_NAME.fullmatch(value):
        raise problem(f"expected the name of an environment variable (letters, digits, _), got {describe(value)}")
    return value


EnvName = Annotated[str, PlainValidator(_env_name, json_schema_input_type=str), DocType("environment variable name")]


def _address(value: Any) -> str:
    if not isinstance(value, str) or value.count("@") != 1 or any(c.isspace() for c in value) \
            or not all(value.split("@")):
        raise problem(f"expected an e-mail address like pilot@example.org, got {describe(value)}")
    return value


Address = Annotated[str, PlainValidator(_address, json_schema_input_type=str), DocType("e-mail address")]


def _url(value: Any) -> str:
    if not isinstance(value, str) or not re.match(r"https?://[^\s/]+", value) or any(c.isspace() for c in value):
        raise problem(f"expected an http:// or https:// URL, got {describe(value)}")
    return value


Url = Annotated[str, PlainValidator(_url, json_schema_input_type=str), DocType("URL")]


# ---------------------------------------------------------------------------- channels


class _Channel(SchemaModel):
    name: Text | None = Field(None, description="what `genios alerts list` and `test` call it, and the journal "
                                                "records deliveries under (default: made from its settings)")
    kinds: list[AlertKind] = Field(list(KINDS), min_length=1, description="the kinds of alert it takes: overdue, "
                                                                          "abort, health, engine, off_mission, "
                                                                          "implausible")
    timeout_s: Number = Field(20.0, gt=0, le=300, description="one delivery attempt gives up after this long (s)")


def _no_password_here(data: Any, handler):
    """A password key gets a sentence of its own, not 'unknown setting'."""
    found = []
    if isinstance(data, Mapping) and "password" in data:
        found.append((("password",), "a password never goes in the configuration file (it is copied, backed up "
                                     "and shown): name a file with password_file, or a variable with password_env"))
        data = {k: v for k, v in data.items() if k != "password"}
    return cross_checks(data, handler, lambda _: found)


class EmailChannelSettings(_Channel):
    """E-mail over SMTP (STARTTLS by default); the password from a file or the environment."""

    type: Literal["email"] = Field(description="e-mail over SMTP")
    to: list[Address] = Field(min_length=1, description="the addresses the alerts go to")
    from_address: Address = Field(description="the sender address")
    host: Text = Field(description="the SMTP server")
    port: Whole = Field(587, ge=1, le=65535, description="its port (587 submission with STARTTLS, 465 TLS, 25)")
    security: Literal["starttls", "tls", "none"] = Field("starttls", description="starttls: upgrade the connection "
                                                                                 "(587); tls: TLS from the start "
                                                                                 "(465); none: plain (a local relay)")
    username: Text | None = Field(None, description="log in as this user (then password_file or password_env)")
    password_file: ConfigPath | None = Field(None, description="a file holding the SMTP password (one line), "
                                                               "readable by the engine's account only")
    password_env: EnvName | None = Field(None, description="or an environment variable holding it")
    ca_file: ConfigPath | None = Field(None, description="a CA certificate (PEM) to trust for the server "
                                                         "(a private CA); default: the system's")

    @model_validator(mode="wrap")
    @classmethod
    def _no_secrets(cls, data, handler):
        return _no_password_here(data, handler)

    @model_validator(mode="after")
    def _credentials(self) -> "EmailChannelSettings":
        given = [k for k in ("password_file", "password_env") if getattr(self, k) is not None]
        if self.username is not None and len(given) != 1:
            raise problem("with a username, give exactly one of password_file or password_env", at=("username",))
        if self.username is None and given:
            raise problem("a password needs a username to log in with", at=(given[0],))
        if self.username is not None and self.security == "none":
            raise problem("would send the password unencrypted: use starttls or tls", at=("security",))
        return self

    def build(self, name: str):
        from engine.alerts.channels import EmailChannel

        return EmailChannel(name=name, kinds=frozenset(self.kinds), timeout_s=self.timeout_s, to=tuple(self.to),
                            from_address=self.from_address, host=self.host, port=self.port, security=self.security,
                            username=self.username, password_file=self.password_file,
                            password_env=self.password_env, ca_file=self.ca_file)

    def default_name(self) -> str:
        return f"email to {', '.join(self.to)}"


class WebhookChannelSettings(_Channel):
    """An HTTP POST of the alert as JSON (a team chat's incoming webhook, a paging service)."""

    type: Literal["webhook"] = Field(description="HTTP POST of the alert JSON")
    url: Url | None = Field(None, description="where to POST (give one of url, url_env, url_file)")
    url_env: EnvName | None = Field(None, description="or an environment variable holding the URL (a URL with a "
                                                      "token in it is a secret)")
    url_file: ConfigPath | None = Field(None, description="or a file holding the URL")
    ca_file: ConfigPath | None = Field(None, description="a CA certificate (PEM) to trust for https (a private CA)")

    @model_validator(mode="after")
    def _one_url(self) -> "WebhookChannelSettings":
        if sum(getattr(self, k) is not None for k in ("url", "url_env", "url_file")) != 1:
            raise problem("give exactly one of url, url_env or url_file")
        return self

    def build(self, name: str):
        from engine.alerts.channels import WebhookChannel

        return WebhookChannel(name=name, kinds=frozenset(self.kinds), timeout_s=self.timeout_s, url=self.url,
                              url_env=self.url_env, url_file=self.url_file, ca_file=self.ca_file)

    def default_name(self) -> str:
        if self.url is not None:
            return "webhook " + re.match(r"https?://[^/?#]+", self.url)[0]
        return f"webhook from ${self.url_env}" if self.url_env else f"webhook from {self.url_file}"


class CommandChannelSettings(_Channel):
    """A program run with the alert JSON on its standard input (exit status 0: delivered)."""

    type: Literal["command"] = Field(description="run a program, the alert JSON on its standard input")
    run: list[Text] = Field(min_length=1, description="the program and its arguments (no shell)")

    def build(self, name: str):
        from engine.alerts.channels import CommandChannel

        return CommandChannel(name=name, kinds=frozenset(self.kinds), timeout_s=self.timeout_s, run=tuple(self.run))

    def default_name(self) -> str:
        return "command " + self.run[0]


ChannelSpec = tagged_union((EmailChannelSettings, WebhookChannelSettings, CommandChannelSettings), "alert channel")


# ---------------------------------------------------------------------------- what calls a pilot


class OverdueSettings(SchemaModel):
    """The glider has not surfaced when expected: last fix + surface time + surfacing interval + margin."""

    enabled: Flag = Field(True, description="call when a glider is overdue, and again when it calls in")
    margin_min: Number = Field(60.0, ge=0, le=1440, description="how late past the expected surfacing (the "
                                                                "glider's surface_time_min + surfacing_interval_h "
                                                                "after its last fix) it is overdue (min)")


class AbortSettings(SchemaModel):
    """An abort (a new ABORT HISTORY entry), a reset, or a surfacing for an unexpected reason."""

    enabled: Flag = Field(True, description="call on an abort, a reset or an unexpected Because: line")
    expected_because: list[Text] = Field(["behavior surface_"], description="a surfacing whose Because: line "
                                         "contains none of these (any case) is unexpected; [] accepts any")


class LimitSettings(SchemaModel):
    """A sensor of the surface dialog that must stay within limits."""

    sensor: Text = Field(description="the sensor's name in the dialog, e.g. m_vacuum")
    label: Text = Field(description="what a pilot calls it, e.g. vacuum")
    min: Number | None = Field(None, description="call when it is below this")
    max: Number | None = Field(None, description="call when it is above this")

    @model_validator(mode="after")
    def _a_limit(self) -> "LimitSettings":
        if self.min is None and self.max is None:
            raise problem("give min, max or both")
        if self.min is not None and self.max is not None and not self.min < self.max:
            raise problem(f"must be more than min ({self.min:g})", at=("max",))
        return self


# Inside the firmware's own abort limits (abend: undervolts 10 V, remaining_charge_min 10 %,
# vacuum 4..12 inHg), so the pilot hears before the glider aborts; a dry leak detect reads
# about 2.5 V.
DEFAULT_LIMITS = [
    {"sensor": "m_battery", "label": "battery", "min": 11.0},
    {"sensor": "m_lithium_battery_relative_charge", "label": "battery charge", "min": 15.0},
    {"sensor": "m_vacuum", "label": "vacuum", "min": 5.0, "max": 11.5},
    {"sensor": "m_leakdetect_voltage", "label": "leak detect (aft)", "min": 2.0},
    {"sensor": "m_leakdetect_voltage_forward", "label": "leak detect (forward)", "min": 2.0},
    {"sensor": "m_leakdetect_voltage_science", "label": "leak detect (science bay)", "min": 2.0},
]


class HealthSettings(SchemaModel):
    """The glider's own health as its surface dialog reports it."""

    enabled: Flag = Field(True, description="call when a sensor is past its limits or device errors rise")
    limits: list[LimitSettings] = Field([dict(x) for x in DEFAULT_LIMITS],
                                        description="the sensors watched (leak detect, vacuum, battery, charge; "
                                                    "default: inside the firmware's abort limits)")
    device_errors: Flag = Field(True, description="call when the devices: error count rose since the previous "
                                                  "surfacing")


class EngineSettings(SchemaModel):
    """The engine cannot do its job for a glider."""

    enabled: Flag = Field(True, description="call when a glider is degraded, stalled, its plans refused, or no "
                                            "engine runs (genios engine watchdog)")
    degraded_min: Number = Field(15.0, ge=0, le=1440, description="a dockserver, journal or conflict outage "
                                                                  "lasting this long (min)")
    stalled_min: Number = Field(10.0, ge=1, le=1440, description="no cycle of the glider finished for this long "
                                                                 "(a hung call, a hung engine) (min)")
    refused_in_a_row: Whole = Field(3, ge=1, le=100, description="this many newest plans refused by the safety "
                                                                 "check in a row")


class OffMissionSettings(SchemaModel):
    """The glider is not where its mission wants it."""

    enabled: Flag = Field(True, description="call when the glider is off its mission")
    max_distance_km: Number = Field(5.0, gt=0, le=1000, description="farther than this from its target (virtual "
                                                                    "mooring) or its line (line control), once it "
                                                                    "had reached them (km) ...")
    for_h: Number = Field(12.0, ge=0, le=240, description="... for longer than this (h)")
    operating_area: Flag = Field(True, description="call at once when a fix is outside the glider's "
                                                   "safety.operating_area")


class ImplausibleSettings(SchemaModel):
    """Input GENIoS doubts and will not plan from (engine.checks.plausibility)."""

    enabled: Flag = Field(True, description="call when a dialog names another vehicle, a fix is one the glider "
                                            "cannot be at (safety.max_distance_from_deployment_km, "
                                            "safety.max_current_mps), or the forecast has no usable value at the "
                                            "glider")


# ---------------------------------------------------------------------------- runtime objects


@dataclass(frozen=True)
class AlertRules:
    """The thresholds engine.alerts.conditions reads (seconds, metres); defaults are the schema's."""

    overdue: bool
    overdue_margin_s: float
    abort: bool
    expected_because: tuple[str, ...]
    health: bool
    limits: tuple[tuple[str, str, float | None, float | None], ...]   # (sensor, label, min, max)
    device_errors: bool
    engine: bool
    degraded_s: float
    stalled_s: float
    refused_in_a_row: int
    off_mission: bool
    max_distance_m: float
    off_for_s: float
    operating_area: bool
    implausible: bool = True


@dataclass(frozen=True)
class AlertConfig:
    channels: tuple                      # engine.alerts.channels objects
    rules: AlertRules
    reminder_s: float                    # 0: no reminders
    retry_attempts: int
    retry_first_s: float
    retry_max_s: float


def _unique_channel_names(data: Mapping) -> list:
    channels = data.get("channels")
    if not isinstance(channels, list):
        return []
    found, seen = [], {}
    for i, c in enumerate(channels):
        name = c.get("name") if isinstance(c, Mapping) else None
        if isinstance(name, str):
            if name in seen:
                found.append((("channels", i, "name"), f"channel {name!r} is named twice (also channels[{seen[name]}])"))
            seen[name] = i
    return found


class AlertSettings(SchemaModel):
    """Who is called when the glider or the engine needs a pilot, and for what."""

    channels: list[ChannelSpec] = Field([], description="how the engine calls: email, webhook or command, several "
                                                        "at once (none: alerts are only journaled and logged)")
    reminder_min: Number = Field(120.0, ge=0, le=10080, description="while a trouble lasts, remind this often "
                                                                    "(min; 0: never)")
    retry_attempts: Whole = Field(8, ge=1, le=100, description="a delivery is tried this many times before it is "
                                                               "given up (journaled either way)")
    retry_first_s: Number = Field(30.0, ge=0.1, le=3600, description="the first retry comes this long after a "
                                                                     "failure, each next one twice as long (s) ...")
    retry_max_s: Number = Field(900.0, ge=0.1, le=86400, description="... but never longer than this (s)")
    overdue: OverdueSettings = Field(OverdueSettings(), description="the glider has not surfaced when expected")
    abort: AbortSettings = Field(AbortSettings(), description="aborts, resets, unexpected reasons for surfacing")
    health: HealthSettings = Field(HealthSettings(), description="leak detect, vacuum, battery, device errors")
    engine: EngineSettings = Field(EngineSettings(), description="the engine cannot do its job")
    off_mission: OffMissionSettings = Field(OffMissionSettings(), description="the glider is not where its mission "
                                                                              "wants it")
    implausible: ImplausibleSettings = Field(ImplausibleSettings(), description="input GENIoS doubts and will not "
                                                                                "plan from")

    _names = cross_checked(_unique_channel_names)

    def build(self) -> AlertConfig:
        names = [c.name or c.default_name() for c in self.channels]
        channels = []
        for i, (c, name) in enumerate(zip(self.channels, names)):
            if names.count(name) > 1 and c.name is None:
                name = f"{name} [{i}]"   # two unnamed channels alike: keep each one's journal rows apart
            channels.append(c.build(name))
        h, o, e, m = self.health, self.overdue, self.engine, self.off_mission
        rules = AlertRules(
            overdue=o.enabled, overdue_margin_s=o.margin_min * 60.0,
            abort=self.abort.enabled, expected_because=tuple(self.abort.expected_because),
            health=h.enabled, limits=tuple((x.sensor, x.label, x.min, x.max) for x in h.limits),
            device_errors=h.device_errors,
            engine=e.enabled, degraded_s=e.degraded_min * 60.0, stalled_s=e.stalled_min * 60.0,
            refused_in_a_row=e.refused_in_a_row,
            off_mission=m.enabled, max_distance_m=m.max_distance_km * 1000.0, off_for_s=m.for_h * 3600.0,
            operating_area=m.operating_area, implausible=self.implausible.enabled,
        )
        return AlertConfig(channels=tuple(channels), rules=rules, reminder_s=self.reminder_min * 60.0,
                           retry_attempts=self.retry_attempts, retry_first_s=self.retry_first_s,
                           retry_max_s=max(self.retry_max_s, self.retry_first_s))
