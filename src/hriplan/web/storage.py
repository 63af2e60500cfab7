"""Persistent storage: clinicians, patients (pseudonymous codes), sessions, answers,
journals, scores and uploaded tasks, through SQLAlchemy (SQLite by default, PostgreSQL
through psycopg 3: ``postgresql+psycopg://...``). The schema is kept by Alembic
migrations (``hriplan.web.migrations``), applied when a ``Store`` opens.

Durability, and what keeps it off the patient's path:

* an answer is committed (one small insert) the moment the tablet sends it, and the
  executor is handed the answer only once it is committed; the server *acknowledges*
  an answer by sending the next robot command, so an acknowledged answer is always
  in the database (a SIGKILL cannot lose it: SQLite in WAL mode has handed the
  commit to the operating system, PostgreSQL has flushed its WAL). SQLite commits it
  in place; for PostgreSQL the writer thread below commits it at once, together with
  whatever else has queued, so the event loop never waits for the server;
* the executor's journal records (several per answer) are written to the session's
  JSON-lines file first (flushed before the next command, fsynced in the background,
  ``hriplan.execution.journal``) and copied to the database by a writer thread that
  commits whatever has queued up in one transaction (a group commit). If the server
  dies before the copy, the start-up recovery (``recover_journal``) takes the missing
  records from the file, so the database ends up with every one of them.

At start-up, sessions that were live are marked ``interrupted`` and keep every answer
recorded so far.
"""

from __future__ import annotations

import json
import logging
import re
import secrets
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Future, InvalidStateError
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from typing import Any

from sqlalchemy import (
    ForeignKey,
    Index,
    Integer,
    String,
    Text,
    create_engine,
    delete,
    event,
    func,
    insert,
    or_,
    select,
    true,
    update,
)
from sqlalchemy.engine import Engine
from sqlalchemy.exc import ArgumentError, IntegrityError, SQLAlchemyError
from sqlalchemy.orm import DeclarativeBase, Mapped, Session, mapped_column, sessionmaker

from hriplan.adaptation.profiles import PatientProfile
from hriplan.errors import HriplanError

log = logging.getLogger("hriplan.web.storage")

PATIENT_CODE_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{1,31}$")
USERNAME_PATTERN = re.compile(r"^[A-Za-z0-9_.-]{2,40}$")
TASK_NAME_PATTERN = re.compile(r"^[a-z0-9][a-z0-9_-]{0,47}$")

LIVE_STATUSES = ("waiting", "running", "paused")
#: ``closed``: an interrupted session the clinician closed as incomplete (not resumed).
FINAL_STATUSES = ("finished", "stopped", "supervisor", "interrupted", "failed", "closed")


class StorageError(HriplanError):
    """A record cannot be stored: duplicate name, bad code, unknown id."""


def utcnow() -> datetime:
    return datetime.now(UTC).replace(tzinfo=None)


class Base(DeclarativeBase):
    pass


class Clinician(Base):
    __tablename__ = "clinicians"
    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    username: Mapped[str] = mapped_column(String(40), unique=True)
    password_hash: Mapped[str] = mapped_column(String(200))
    is_admin: Mapped[bool] = mapped_column(default=False)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    # Added by migration 0004 (access and audit): a deactivated user cannot sign in;
    # a team shares its patients.
    active: Mapped[bool] = mapped_column(default=True, server_default=true())
    team: Mapped[str | None] = mapped_column(String(40), default=None)

    @property
    def role(self) -> str:
        return "admin" if self.is_admin else "clinician"


class Patient(Base):
    __tablename__ = "patients"
    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    code: Mapped[str] = mapped_column(String(32), unique=True)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    created_by: Mapped[int | None] = mapped_column(ForeignKey("clinicians.id"))
    # Added by migration 0004: who the patient belongs to (a clinician and/or a team).
    # A plain integer, not a foreign key: SQLite cannot add a constraint to a table in
    # place, and rebuilding ``patients`` (referenced by every session) is not additive.
    clinician_id: Mapped[int | None] = mapped_column(Integer, default=None)
    team: Mapped[str | None] = mapped_column(String(40), default=None)


class SessionRow(Base):
    __tablename__ = "sessions"
    id: Mapped[str] = mapped_column(String(32), primary_key=True)
    patient_id: Mapped[int] = mapped_column(ForeignKey("patients.id"))
    clinician_id: Mapped[int | None] = mapped_column(ForeignKey("clinicians.id"))
    task_name: Mapped[str] = mapped_column(String(48))
    task_yaml: Mapped[str] = mapped_column(Text)
    language: Mapped[str] = mapped_column(String(8))
    status: Mapped[str] = mapped_column(String(16), default="waiting")
    end_reason: Mapped[str | None] = mapped_column(Text, default=None)
    pairing_code_hash: Mapped[str | None] = mapped_column(String(64), default=None)
    pairing_expires_at: Mapped[datetime | None] = mapped_column(default=None)
    tablet_token_hash: Mapped[str | None] = mapped_column(String(64), default=None)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    started_at: Mapped[datetime | None] = mapped_column(default=None)
    ended_at: Mapped[datetime | None] = mapped_column(default=None)
    result_json: Mapped[str | None] = mapped_column(Text, default=None)
    # Added by migration 0005 (patient profiles): whether and how the session was adapted
    # to its patient, and the last journal record added to the patient's profile.
    adaptation_json: Mapped[str | None] = mapped_column(Text, default=None)
    profile_seq: Mapped[int | None] = mapped_column(Integer, default=None)


class ProfileRow(Base):
    """A patient's interaction profile (migration 0005): ``PatientProfile.to_dict`` as JSON,
    learned from the patient's web sessions, reset by a clinician."""

    __tablename__ = "patient_profiles"
    patient_id: Mapped[int] = mapped_column(ForeignKey("patients.id"), primary_key=True)
    profile_json: Mapped[str] = mapped_column(Text)
    sessions: Mapped[int] = mapped_column(default=0)
    updated_at: Mapped[datetime] = mapped_column(default=utcnow)


class AnswerRow(Base):
    __tablename__ = "answers"
    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    session_id: Mapped[str] = mapped_column(ForeignKey("sessions.id"), index=True)
    component: Mapped[str] = mapped_column(String(80))
    act: Mapped[str | None] = mapped_column(String(80), default=None)
    value: Mapped[str | None] = mapped_column(Text, default=None)
    attempt: Mapped[int] = mapped_column(default=1)
    modality: Mapped[str] = mapped_column(String(16), default="touch")
    at: Mapped[datetime] = mapped_column(default=utcnow)


class JournalRow(Base):
    __tablename__ = "journal"
    __table_args__ = (Index("ux_journal_session_seq", "session_id", "seq", unique=True),)
    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    session_id: Mapped[str] = mapped_column(ForeignKey("sessions.id"), index=True)
    seq: Mapped[int] = mapped_column()
    kind: Mapped[str] = mapped_column(String(32))
    at: Mapped[datetime] = mapped_column(default=utcnow)
    payload_json: Mapped[str] = mapped_column(Text)


class TaskRow(Base):
    __tablename__ = "tasks"
    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(48), unique=True)
    yaml_text: Mapped[str] = mapped_column(Text)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    created_by: Mapped[int | None] = mapped_column(ForeignKey("clinicians.id"))


class BrowserSessionRow(Base):
    """A clinician's sign-in; the cookie holds the id whose digest is the key."""

    __tablename__ = "browser_sessions"
    id_hash: Mapped[str] = mapped_column(String(64), primary_key=True)
    clinician_id: Mapped[int] = mapped_column(ForeignKey("clinicians.id"), index=True)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    expires_at: Mapped[datetime] = mapped_column()


class NoteRow(Base):
    """A clinician's note on a session (migration 0004); its author may edit it."""

    __tablename__ = "session_notes"
    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    session_id: Mapped[str] = mapped_column(ForeignKey("sessions.id"), index=True)
    clinician_id: Mapped[int | None] = mapped_column(ForeignKey("clinicians.id"))
    text: Mapped[str] = mapped_column(Text)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    updated_at: Mapped[datetime] = mapped_column(default=utcnow)


class AuditRow(Base):
    """One line of the append-only audit log (migration 0004 adds triggers refusing
    UPDATE and DELETE); the user name is copied so the line outlives renames."""

    __tablename__ = "audit_log"
    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    at: Mapped[datetime] = mapped_column(default=utcnow, index=True)
    clinician_id: Mapped[int | None] = mapped_column(Integer, default=None)
    username: Mapped[str | None] = mapped_column(String(40), default=None)
    action: Mapped[str] = mapped_column(String(16))
    outcome: Mapped[str] = mapped_column(String(16))
    patient_code: Mapped[str | None] = mapped_column(String(32), default=None, index=True)
    target: Mapped[str] = mapped_column(String(200))
    detail: Mapped[str | None] = mapped_column(Text, default=None)


class SettingRow(Base):
    __tablename__ = "settings"
    key: Mapped[str] = mapped_column(String(40), primary_key=True)
    value: Mapped[str] = mapped_column(Text)


@dataclass(frozen=True, slots=True)
class SessionView:
    """A session as the pages show it (detached from the database)."""

    id: str
    patient_code: str
    task_name: str
    language: str
    status: str
    end_reason: str | None
    created_at: datetime
    started_at: datetime | None
    ended_at: datetime | None
    result: Mapping[str, Any] | None
    paired: bool
    clinician_name: str | None = None  # who created and ran it (not who is viewing)
    adaptation: Mapping[str, Any] | None = None  # whether and how it was adapted (0005)


@dataclass(frozen=True, slots=True)
class PatientView:
    """A patient and who it belongs to (detached from the database)."""

    id: int
    code: str
    created_at: datetime
    clinician_id: int | None
    clinician_name: str | None
    team: str | None


@dataclass(frozen=True, slots=True)
class NoteView:
    id: int
    session_id: str
    clinician_id: int | None
    author: str | None
    text: str
    created_at: datetime
    updated_at: datetime


@dataclass(frozen=True, slots=True)
class AuditEntry:
    id: int
    at: datetime
    username: str | None
    action: str
    outcome: str
    patient_code: str | None
    target: str
    detail: str | None


#: What the audit log records.
AUDIT_ACTIONS = ("view", "export", "change")
AUDIT_OUTCOMES = ("ok", "refused")


@dataclass(frozen=True, slots=True)
class AnswerView:
    component: str
    act: str | None
    value: str | None
    attempt: int
    modality: str
    at: datetime


@dataclass(frozen=True, slots=True)
class JournalView:
    seq: int
    kind: str
    at: datetime
    payload: Mapping[str, Any]


class Store:
    """All database access of the web app; each method is one short transaction."""

    def __init__(self, url: str, *, upgrade: bool = True) -> None:
        connect_args: dict[str, Any] = {}
        if url.startswith("sqlite"):
            connect_args["check_same_thread"] = False
        try:
            self.engine: Engine = create_engine(url, connect_args=connect_args)
        except (ArgumentError, ModuleNotFoundError) as error:
            raise StorageError(
                f"cannot use the database URL {_safe_url(url)!r}: {error}",
                hint="e.g. sqlite:////path/hriplan.db or postgresql+psycopg://user@host/db "
                "(PostgreSQL needs psycopg: install the web extra)",
            ) from None
        if url.startswith("sqlite"):
            event.listen(self.engine, "connect", _sqlite_pragmas)
        if upgrade:
            from hriplan.web import migrations

            migrations.upgrade(self.engine)
        self._sessions = sessionmaker(self.engine, expire_on_commit=False)
        self._journal_writer: JournalWriter | None = None
        self.inline_answers = self.engine.dialect.name == "sqlite"
        self._writer_lock = threading.Lock()
        # One profile change at a time in this process (SQLite has no row locks; a
        # PostgreSQL server also locks the rows, for a second process).
        self._profile_lock = threading.Lock()

    def close(self) -> None:
        """Commit the journal records still queued, then release the connections."""
        writer, self._journal_writer = self._journal_writer, None
        if writer is not None:
            writer.close()
        self.engine.dispose()

    @contextmanager
    def _tx(self) -> Iterator[Session]:
        with self._sessions.begin() as session:
            yield session

    # --- settings -------------------------------------------------------------------
    def get_setting(self, key: str) -> str | None:
        with self._tx() as db:
            row = db.get(SettingRow, key)
            return None if row is None else row.value

    def set_setting(self, key: str, value: str | None) -> None:
        with self._tx() as db:
            row = db.get(SettingRow, key)
            if value is None:
                if row is not None:
                    db.delete(row)
            elif row is None:
                db.add(SettingRow(key=key, value=value))
            else:
                row.value = value

    def secret_key(self) -> str:
        """The server's signing key, created on first use and kept across restarts."""
        existing = self.get_setting("secret_key")
        if existing:
            return existing
        key = secrets.token_urlsafe(48)
        try:
            with self._tx() as db:
                db.add(SettingRow(key="secret_key", value=key))
        except IntegrityError:
            stored = self.get_setting("secret_key")
            assert stored is not None
            return stored
        return key

    # --- clinicians -----------------------------------------------------------------
    def clinician_count(self) -> int:
        with self._tx() as db:
            return int(db.scalar(select(func.count()).select_from(Clinician)) or 0)

    def add_clinician(self, username: str, password_hash: str, *, is_admin: bool) -> int:
        if not USERNAME_PATTERN.match(username):
            raise StorageError(
                f"invalid user name {username!r}",
                hint="use 2-40 letters, digits, '.', '_' or '-'",
            )
        try:
            with self._tx() as db:
                row = Clinician(username=username, password_hash=password_hash, is_admin=is_admin)
                db.add(row)
                db.flush()
                return row.id
        except IntegrityError:
            raise StorageError(f"user {username!r} already exists") from None

    def clinician_by_name(self, username: str) -> Clinician | None:
        with self._tx() as db:
            return db.scalar(select(Clinician).where(Clinician.username == username))

    def clinician_by_id(self, clinician_id: int) -> Clinician | None:
        with self._tx() as db:
            return db.get(Clinician, clinician_id)

    def set_password_hash(self, clinician_id: int, password_hash: str) -> None:
        with self._tx() as db:
            row = db.get(Clinician, clinician_id)
            if row is not None:
                row.password_hash = password_hash

    def change_password(self, clinician_id: int, password_hash: str) -> int:
        """Set a new password and sign the clinician out everywhere; sessions revoked."""
        with self._tx() as db:
            row = db.get(Clinician, clinician_id)
            if row is None:
                raise StorageError(f"no clinician {clinician_id}")
            row.password_hash = password_hash
            result = db.execute(
                delete(BrowserSessionRow).where(BrowserSessionRow.clinician_id == clinician_id)
            )
            return int(result.rowcount or 0)  # type: ignore[attr-defined]

    # --- browser sessions (sign-ins) ------------------------------------------------
    def add_browser_session(self, id_hash: str, clinician_id: int, max_age_s: float) -> None:
        now = utcnow()
        with self._tx() as db:
            db.execute(delete(BrowserSessionRow).where(BrowserSessionRow.expires_at <= now))
            db.add(
                BrowserSessionRow(
                    id_hash=id_hash,
                    clinician_id=clinician_id,
                    created_at=now,
                    expires_at=now + timedelta(seconds=max_age_s),
                )
            )

    def browser_session_clinician(self, id_hash: str) -> int | None:
        """Who is signed in with this session, if it exists and has not expired."""
        with self._tx() as db:
            row = db.get(BrowserSessionRow, id_hash)
            if row is None or row.expires_at <= utcnow():
                return None
            return row.clinician_id

    def delete_browser_session(self, id_hash: str) -> None:
        with self._tx() as db:
            db.execute(delete(BrowserSessionRow).where(BrowserSessionRow.id_hash == id_hash))

    # --- patients -------------------------------------------------------------------
    def add_patient(self, code: str, clinician_id: int | None, team: str | None = None) -> int:
        """Register a patient; it belongs to the clinician who registers it (and their team)."""
        code = code.strip()
        if not PATIENT_CODE_PATTERN.match(code):
            raise StorageError(
                f"invalid patient code {code!r}",
                hint="a pseudonymous code of 2-32 letters, digits, '_' or '-' (never a name)",
            )
        try:
            with self._tx() as db:
                row = Patient(
                    code=code, created_by=clinician_id, clinician_id=clinician_id, team=team
                )
                db.add(row)
                db.flush()
                return row.id
        except IntegrityError:
            raise StorageError(f"patient code {code!r} is already registered") from None

    def patients(self) -> list[tuple[int, str, datetime]]:
        with self._tx() as db:
            rows = db.scalars(select(Patient).order_by(Patient.code)).all()
            return [(p.id, p.code, p.created_at) for p in rows]

    def patient_id(self, code: str) -> int | None:
        with self._tx() as db:
            row = db.scalar(select(Patient).where(Patient.code == code))
            return None if row is None else row.id

    # --- tasks ----------------------------------------------------------------------
    def save_task(self, name: str, yaml_text: str, clinician_id: int | None) -> None:
        if not TASK_NAME_PATTERN.match(name):
            raise StorageError(
                f"invalid task name {name!r}",
                hint="lower-case letters, digits, '_' or '-', at most 48 characters",
            )
        try:
            with self._tx() as db:
                db.add(TaskRow(name=name, yaml_text=yaml_text, created_by=clinician_id))
        except IntegrityError:
            raise StorageError(
                f"a saved task named {name!r} already exists", hint="choose another name"
            ) from None

    def task_yaml(self, name: str) -> str | None:
        with self._tx() as db:
            row = db.scalar(select(TaskRow).where(TaskRow.name == name))
            return None if row is None else row.yaml_text

    def task_names(self) -> list[str]:
        with self._tx() as db:
            return list(db.scalars(select(TaskRow.name).order_by(TaskRow.name)).all())

    # --- sessions -------------------------------------------------------------------
    def create_session(
        self,
        *,
        patient_id: int,
        clinician_id: int | None,
        task_name: str,
        task_yaml: str,
        language: str,
        pairing_code_hash: str,
        pairing_expires_at: datetime,
        adaptation: Mapping[str, Any] | None = None,
    ) -> str:
        """A new session; ``adaptation`` records whether and how it is adapted to its patient."""
        session_id = secrets.token_hex(8)
        with self._tx() as db:
            db.add(
                SessionRow(
                    id=session_id,
                    patient_id=patient_id,
                    clinician_id=clinician_id,
                    task_name=task_name,
                    task_yaml=task_yaml,
                    language=language,
                    pairing_code_hash=pairing_code_hash,
                    pairing_expires_at=pairing_expires_at,
                    adaptation_json=(
                        None if adaptation is None else json.dumps(adaptation, default=str)
                    ),
                )
            )
        return session_id

    def session_row(self, session_id: str) -> SessionRow | None:
        with self._tx() as db:
            return db.get(SessionRow, session_id)

    def session_view(self, session_id: str) -> SessionView | None:
        with self._tx() as db:
            row = db.get(SessionRow, session_id)
            if row is None:
                return None
            patient = db.get(Patient, row.patient_id)
            clinician = db.get(Clinician, row.clinician_id) if row.clinician_id else None
            return _view(row, patient.code if patient else "?",
                         clinician.username if clinician else None)

    def sessions(self, limit: int = 100) -> list[SessionView]:
        with self._tx() as db:
            stmt = (
                select(SessionRow, Patient.code)
                .join(Patient, Patient.id == SessionRow.patient_id)
                .order_by(SessionRow.created_at.desc())
                .limit(limit)
            )
            return [_view(row, code) for row, code in db.execute(stmt).all()]

    def set_status(
        self, session_id: str, status: str, *, end_reason: str | None = None
    ) -> None:
        with self._tx() as db:
            row = db.get(SessionRow, session_id)
            if row is None:
                raise StorageError(f"no session {session_id!r}")
            row.status = status
            if status == "running" and row.started_at is None:
                row.started_at = utcnow()
            if status in FINAL_STATUSES:
                row.ended_at = utcnow()
                row.end_reason = end_reason

    def set_result(self, session_id: str, result: Mapping[str, Any]) -> None:
        with self._tx() as db:
            row = db.get(SessionRow, session_id)
            if row is not None:
                row.result_json = json.dumps(result, default=str)

    def pair(self, session_id: str, code_hash: str, token_hash: str) -> bool:
        """Consume the one-time pairing code; ``True`` if it matched and was still valid."""
        with self._tx() as db:
            result = db.execute(
                update(SessionRow)
                .where(
                    SessionRow.id == session_id,
                    SessionRow.pairing_code_hash == code_hash,
                    SessionRow.pairing_expires_at > utcnow(),
                    SessionRow.status.in_(LIVE_STATUSES),
                )
                .values(pairing_code_hash=None, tablet_token_hash=token_hash)
            )
            return bool(result.rowcount)  # type: ignore[attr-defined]

    def session_for_pairing_code(self, code_hash: str) -> str | None:
        with self._tx() as db:
            return db.scalar(
                select(SessionRow.id).where(SessionRow.pairing_code_hash == code_hash)
            )

    def session_for_tablet_token(self, token_hash: str) -> str | None:
        with self._tx() as db:
            return db.scalar(
                select(SessionRow.id).where(SessionRow.tablet_token_hash == token_hash)
            )

    def renew_pairing(self, session_id: str, code_hash: str, expires_at: datetime) -> None:
        """Issue a new pairing code; the tablet paired so far loses access."""
        with self._tx() as db:
            row = db.get(SessionRow, session_id)
            if row is None:
                raise StorageError(f"no session {session_id!r}")
            row.pairing_code_hash = code_hash
            row.pairing_expires_at = expires_at
            row.tablet_token_hash = None

    def mark_interrupted(self) -> list[str]:
        """Mark every session left live by a previous server process as interrupted."""
        with self._tx() as db:
            ids = list(
                db.scalars(select(SessionRow.id).where(SessionRow.status.in_(LIVE_STATUSES)))
            )
            for session_id in ids:
                row = db.get(SessionRow, session_id)
                assert row is not None
                row.status = "interrupted"
                row.ended_at = utcnow()
                row.end_reason = "the server stopped while the session was running"
                row.pairing_code_hash = None
                row.tablet_token_hash = None
            return ids

    def reopen_interrupted(
        self, session_id: str, code_hash: str, expires_at: datetime
    ) -> bool:
        """An interrupted session becomes live again (waiting for its tablet, a new pairing
        code), keeping its answers and journal; ``False`` if it is not interrupted (any
        more: two clinicians resumed it at once)."""
        with self._tx() as db:
            result = db.execute(
                update(SessionRow)
                .where(SessionRow.id == session_id, SessionRow.status == "interrupted")
                .values(status="waiting", ended_at=None, end_reason=None, result_json=None,
                        pairing_code_hash=code_hash, pairing_expires_at=expires_at,
                        tablet_token_hash=None)
            )
            return bool(result.rowcount)  # type: ignore[attr-defined]

    def close_interrupted(
        self, session_id: str, result: Mapping[str, Any], reason: str
    ) -> bool:
        """An interrupted session is closed as incomplete with its partial ``result``;
        ``False`` if it is not interrupted (any more)."""
        with self._tx() as db:
            closed = db.execute(
                update(SessionRow)
                .where(SessionRow.id == session_id, SessionRow.status == "interrupted")
                .values(status="closed", end_reason=reason,
                        result_json=json.dumps(result, default=str))
            )
            return bool(closed.rowcount)  # type: ignore[attr-defined]

    # --- answers and journal --------------------------------------------------------
    def add_answer(
        self,
        session_id: str,
        *,
        component: str,
        act: str | None,
        value: str | None,
        attempt: int,
        modality: str,
    ) -> None:
        """Commit one answer now, in the caller's thread."""
        row = _answer_row(session_id, component, act, value, attempt, modality)
        with self.engine.begin() as connection:
            connection.execute(_INSERT_ANSWER, row)  # one compiled statement, reused

    def queue_answer(
        self,
        session_id: str,
        *,
        component: str,
        act: str | None,
        value: str | None,
        attempt: int,
        modality: str,
    ) -> Future[None]:
        """Commit one answer; the future is resolved once it is committed. The web session
        holds the answer back from the executor until then, so the next command, which
        acknowledges it, always follows its commit.

        SQLite (``inline_answers``): committed here and now — a WAL append of a few
        hundred microseconds, cheaper than handing it to a thread. A database server
        (PostgreSQL: a round trip and a WAL flush per commit): handed to the writer
        thread, which commits it at once with whatever else has queued (a group commit),
        so the event loop never waits for the server."""
        row = _answer_row(session_id, component, act, value, attempt, modality)
        if self.inline_answers:
            done: Future[None] = Future()
            try:
                with self.engine.begin() as connection:
                    connection.execute(_INSERT_ANSWER, row)
            except SQLAlchemyError as error:
                done.set_exception(error)
            else:
                done.set_result(None)
            return done
        future = self._writer().submit(row, _INSERT_ANSWER)
        assert future is not None
        return future

    def answers(self, session_id: str) -> list[AnswerView]:
        self.flush_journal()  # queued answers included
        with self._tx() as db:
            rows = db.scalars(
                select(AnswerRow).where(AnswerRow.session_id == session_id).order_by(AnswerRow.id)
            ).all()
            return [
                AnswerView(r.component, r.act, r.value, r.attempt, r.modality, r.at) for r in rows
            ]

    def add_journal(self, session_id: str, seq: int, kind: str, payload: Mapping[str, Any]) -> None:
        """Queue one journal record for the writer thread (see the module's docstring)."""
        row = {
            "session_id": session_id,
            "seq": seq,
            "kind": _clip(kind, 32),
            "at": utcnow(),
            "payload_json": json.dumps(payload, default=str),
        }
        self._writer().submit(row)

    def flush_journal(self, timeout_s: float | None = 30.0) -> bool:
        """Wait until every queued row (journal records, answers) is committed; ``False`` on
        timeout."""
        writer = self._journal_writer
        return True if writer is None else writer.flush(timeout_s)

    def _writer(self) -> JournalWriter:
        with self._writer_lock:
            if self._journal_writer is None:
                self._journal_writer = JournalWriter(self.engine)
            return self._journal_writer

    def journal(self, session_id: str, kinds: Sequence[str] | None = None) -> list[JournalView]:
        self.flush_journal()  # read what was written, queued records included
        with self._tx() as db:
            stmt = select(JournalRow).where(JournalRow.session_id == session_id)
            if kinds:
                stmt = stmt.where(JournalRow.kind.in_(list(kinds)))
            rows = db.scalars(stmt.order_by(JournalRow.seq, JournalRow.id)).all()
            return [JournalView(r.seq, r.kind, r.at, json.loads(r.payload_json)) for r in rows]

    def recover_journal(self, session_id: str, records: Sequence[Mapping[str, Any]]) -> int:
        """Store the records of a session's journal file the database does not hold yet
        (record *n* of the file is ``seq`` *n*); how many were added."""
        self.flush_journal()
        with self._tx() as db:
            stored = select(JournalRow.seq).where(JournalRow.session_id == session_id)
            have = set(db.scalars(stored))
            missing = [
                {
                    "session_id": session_id,
                    "seq": seq,
                    "kind": _clip(str(record.get("type", "record")), 32),
                    "at": _record_time(record),
                    "payload_json": json.dumps(record, default=str),
                }
                for seq, record in enumerate(records, start=1)
                if seq not in have
            ]
            if missing:
                db.execute(insert(JournalRow), missing)
            return len(missing)

    # --- access: users, patients' owners (migration 0004) -----------------------------
    def clinicians(self) -> list[Clinician]:
        with self._tx() as db:
            return list(db.scalars(select(Clinician).order_by(Clinician.username)).all())

    def update_clinician(
        self,
        clinician_id: int,
        *,
        is_admin: bool | None = None,
        active: bool | None = None,
        team: str | None = None,
        clear_team: bool = False,
    ) -> None:
        """Change a user's role, team or activity; deactivating signs them out everywhere."""
        if team is not None and not TEAM_PATTERN.match(team):
            raise StorageError(f"invalid team name {team!r}", hint=TEAM_HINT)
        with self._tx() as db:
            row = db.get(Clinician, clinician_id)
            if row is None:
                raise StorageError(f"no user {clinician_id}")
            if is_admin is not None:
                row.is_admin = is_admin
            if active is not None:
                row.active = active
                if not active:
                    db.execute(
                        delete(BrowserSessionRow).where(
                            BrowserSessionRow.clinician_id == clinician_id
                        )
                    )
            if team is not None or clear_team:
                row.team = team
            db.flush()
            admins = db.scalar(
                select(func.count()).select_from(Clinician).where(
                    Clinician.is_admin.is_(True), Clinician.active.is_(True)
                )
            )
            if not admins:
                raise StorageError(
                    "that would leave no active admin", hint="make another user admin first"
                )

    def patient(self, code: str) -> PatientView | None:
        with self._tx() as db:
            row = db.scalar(select(Patient).where(Patient.code == code))
            return None if row is None else _patient_view(db, row)

    def patient_by_id(self, patient_id: int) -> PatientView | None:
        with self._tx() as db:
            row = db.get(Patient, patient_id)
            return None if row is None else _patient_view(db, row)

    def visible_patients(self, clinician: Clinician) -> list[PatientView]:
        """The patients ``clinician`` may see: all for an admin; else theirs and their team's."""
        with self._tx() as db:
            stmt = select(Patient).order_by(Patient.code)
            if not clinician.is_admin:
                stmt = stmt.where(_visible_to(clinician))
            return [_patient_view(db, row) for row in db.scalars(stmt).all()]

    def assign_patient(self, code: str, clinician_id: int | None, team: str | None) -> None:
        """Give a patient to a clinician and/or a team (``None``: to nobody but admins)."""
        if team is not None and not TEAM_PATTERN.match(team):
            raise StorageError(f"invalid team name {team!r}", hint=TEAM_HINT)
        with self._tx() as db:
            row = db.scalar(select(Patient).where(Patient.code == code))
            if row is None:
                raise StorageError(f"unknown patient code {code!r}")
            if clinician_id is not None and db.get(Clinician, clinician_id) is None:
                raise StorageError(f"no user {clinician_id}")
            row.clinician_id = clinician_id
            row.team = team

    def sessions_of(
        self, patient_ids: Sequence[int] | None, limit: int = 100
    ) -> list[SessionView]:
        """The newest sessions of these patients (``None``: of every patient)."""
        with self._tx() as db:
            stmt = (
                select(SessionRow, Patient.code, Clinician.username)
                .join(Patient, Patient.id == SessionRow.patient_id)
                .outerjoin(Clinician, Clinician.id == SessionRow.clinician_id)
                .order_by(SessionRow.created_at.desc())
                .limit(limit)
            )
            if patient_ids is not None:
                stmt = stmt.where(SessionRow.patient_id.in_(list(patient_ids)))
            return [_view(row, code, name) for row, code, name in db.execute(stmt).all()]

    def session_patient(self, session_id: str) -> PatientView | None:
        with self._tx() as db:
            row = db.get(SessionRow, session_id)
            if row is None:
                return None
            patient = db.get(Patient, row.patient_id)
            return None if patient is None else _patient_view(db, patient)

    # --- notes on sessions (migration 0004) ------------------------------------------
    def add_note(self, session_id: str, clinician_id: int, text: str) -> int:
        text = _note_text(text)
        with self._tx() as db:
            if db.get(SessionRow, session_id) is None:
                raise StorageError(f"no session {session_id!r}")
            row = NoteRow(session_id=session_id, clinician_id=clinician_id, text=text)
            db.add(row)
            db.flush()
            return row.id

    def update_note(self, note_id: int, clinician_id: int, text: str) -> str:
        """Edit a note; only its author may. Returns the note's session id."""
        text = _note_text(text)
        with self._tx() as db:
            row = db.get(NoteRow, note_id)
            if row is None:
                raise StorageError(f"no note {note_id}")
            if row.clinician_id != clinician_id:
                raise StorageError("only the author of a note can edit it")
            row.text = text
            row.updated_at = utcnow()
            return row.session_id

    def note(self, note_id: int) -> NoteView | None:
        with self._tx() as db:
            row = db.get(NoteRow, note_id)
            return None if row is None else _note_view(db, row)

    def notes(self, session_ids: Sequence[str]) -> list[NoteView]:
        """The notes of these sessions, oldest first."""
        with self._tx() as db:
            rows = db.scalars(
                select(NoteRow)
                .where(NoteRow.session_id.in_(list(session_ids)))
                .order_by(NoteRow.created_at, NoteRow.id)
            ).all()
            return [_note_view(db, row) for row in rows]

    # --- the audit log (append-only; migration 0004) ----------------------------------
    def audit(
        self,
        *,
        clinician: Clinician | None,
        action: str,
        outcome: str,
        target: str,
        patient_code: str | None = None,
        detail: str | None = None,
    ) -> None:
        """Append one line: who did what to which patient's data, and whether it was allowed."""
        if action not in AUDIT_ACTIONS or outcome not in AUDIT_OUTCOMES:
            raise StorageError(f"unknown audit action/outcome {action!r}/{outcome!r}")
        with self._tx() as db:
            db.add(
                AuditRow(
                    clinician_id=clinician.id if clinician else None,
                    username=clinician.username if clinician else None,
                    action=action,
                    outcome=outcome,
                    patient_code=None if patient_code is None else patient_code[:32],
                    target=target[:200],
                    detail=detail,
                )
            )

    def audit_entries(
        self, *, patient_code: str | None = None, outcome: str | None = None, limit: int = 500
    ) -> list[AuditEntry]:
        """The newest lines first, optionally of one patient or one outcome."""
        with self._tx() as db:
            stmt = select(AuditRow).order_by(AuditRow.id.desc()).limit(limit)
            if patient_code:
                stmt = stmt.where(AuditRow.patient_code == patient_code)
            if outcome:
                stmt = stmt.where(AuditRow.outcome == outcome)
            return [
                AuditEntry(r.id, r.at, r.username, r.action, r.outcome, r.patient_code,
                           r.target, r.detail)
                for r in db.scalars(stmt).all()
            ]

    # --- patient profiles (migration 0005) ------------------------------------------
    def patient_profile(self, patient_id: int) -> PatientProfile | None:
        """The patient's profile (``None``: nothing learned or reset yet); an unreadable
        stored profile is a ``StorageError`` saying to reset it."""
        with self._tx() as db:
            row = db.get(ProfileRow, patient_id)
            return None if row is None else _profile_of(row)

    def profile_sessions(self, patient_ids: Sequence[int]) -> dict[int, int]:
        """patient id → sessions in their profile, for the patients that have one."""
        with self._tx() as db:
            rows = db.execute(
                select(ProfileRow.patient_id, ProfileRow.sessions).where(
                    ProfileRow.patient_id.in_(list(patient_ids)), ProfileRow.sessions > 0
                )
            ).all()
            return {int(pid): int(n) for pid, n in rows}

    def save_profile(self, patient_id: int, profile: PatientProfile) -> None:
        """Store ``profile`` as the patient's (an import; learning uses ``learn_session``)."""
        with self._profile_lock, self._tx() as db:
            if db.get(Patient, patient_id) is None:
                raise StorageError(f"no patient {patient_id}")
            _put_profile(db, patient_id, profile)

    def reset_profile(self, patient_id: int) -> int:
        """Forget what was learned about the patient (the clinician's reset); how many
        sessions the profile held. Sessions learned before stay learned: never again."""
        with self._profile_lock, self._tx() as db:
            patient = db.get(Patient, patient_id)
            if patient is None:
                raise StorageError(f"no patient {patient_id}")
            row = db.get(ProfileRow, patient_id, with_for_update=True)
            forgotten = 0 if row is None else row.sessions
            _put_profile(db, patient_id, PatientProfile(patient.code).reset())
            return forgotten

    def learn_session(
        self,
        session_id: str,
        learn: Callable[[PatientProfile, Sequence[Mapping[str, Any]]], PatientProfile],
    ) -> PatientProfile | None:
        """Add to the patient's profile the session's journal records not learned yet
        (``learn(profile, records)`` gives the new profile), in one transaction that also
        notes the last record learned, so no record is ever learned twice; ``None`` when
        there was nothing new."""
        self.flush_journal()
        with self._profile_lock, self._tx() as db:
            session = db.get(SessionRow, session_id, with_for_update=True)
            if session is None:
                raise StorageError(f"no session {session_id!r}")
            after = session.profile_seq or 0
            rows = db.scalars(
                select(JournalRow)
                .where(JournalRow.session_id == session_id, JournalRow.seq > after)
                .order_by(JournalRow.seq)
            ).all()
            if not rows:
                return None
            patient = db.get(Patient, session.patient_id)
            assert patient is not None
            row = db.get(ProfileRow, session.patient_id, with_for_update=True)
            current = PatientProfile(patient.code) if row is None else _profile_of(row)
            learned = learn(current, [json.loads(r.payload_json) for r in rows])
            _put_profile(db, session.patient_id, learned)
            session.profile_seq = rows[-1].seq
            return learned


def _profile_of(row: ProfileRow) -> PatientProfile:
    try:
        data = json.loads(row.profile_json)
        if not isinstance(data, dict):
            raise ValueError("not an object")
        return PatientProfile.from_dict(data, f"the stored profile of patient {row.patient_id}")
    except (ValueError, HriplanError) as error:
        raise StorageError(
            f"the stored profile of patient {row.patient_id} is unreadable ({error})",
            hint="reset the patient's profile on their record page",
        ) from None


def _put_profile(db: Session, patient_id: int, profile: PatientProfile) -> None:
    row = db.get(ProfileRow, patient_id)
    text = json.dumps(profile.to_dict())
    if row is None:
        db.add(ProfileRow(patient_id=patient_id, profile_json=text, sessions=profile.sessions,
                          updated_at=utcnow()))
    else:
        row.profile_json, row.sessions, row.updated_at = text, profile.sessions, utcnow()


_INSERT_ANSWER = insert(Base.metadata.tables["answers"])
_INSERT_JOURNAL = insert(Base.metadata.tables["journal"])

#: Seconds the writer thread lets journal rows gather before one commit takes them all.
GROUP_COMMIT_WAIT_S = 0.05


class JournalWriter:
    """Commits queued rows on its own thread, all pending ones in one transaction.

    The event loop only appends to a list; the thread takes the whole list and inserts
    it at once (a group commit), so fifty busy sessions cost a few commits a second,
    not hundreds, and the loop never waits for the database. Journal rows wait up to
    ``GROUP_COMMIT_WAIT_S`` for more to gather; an answer is committed at once, with
    whatever else has queued, and its future is resolved only after the commit.

    A batch that fails is retried row by row. A journal row that still fails is logged
    and dropped here only (the session's journal file keeps it, and ``recover_journal``
    copies it again); an answer that still fails fails its future, and the caller
    stores it itself.
    """

    def __init__(self, engine: Engine) -> None:
        self._engine = engine
        self._queue: list[tuple[Any, dict[str, Any], Future[None] | None]] = []
        self._condition = threading.Condition()
        self._submitted = 0
        self._done = 0
        self._closing = False
        self._urgent = 0  # callers waiting in ``flush`` or answers queued: no gathering
        self.batches = 0
        self.failed_rows = 0
        self._thread = threading.Thread(target=self._run, name="db-group-commit", daemon=True)
        self._thread.start()

    def submit(self, row: dict[str, Any], table: Any = None) -> Future[None] | None:
        """Queue ``row`` for ``table`` (the journal by default). For anything but a journal
        row, a future resolved once the row is committed."""
        future: Future[None] | None = None if table is None else Future()
        with self._condition:
            if self._closing:
                raise StorageError("the database writer is closed")
            self._queue.append((table if table is not None else _INSERT_JOURNAL, row, future))
            self._submitted += 1
            if future is not None:
                self._urgent += 1
                self._condition.notify_all()
            elif len(self._queue) == 1:  # the thread waits only on an empty queue
                self._condition.notify_all()
        return future

    def flush(self, timeout_s: float | None = None) -> bool:
        with self._condition:
            target = self._submitted
            if self._done >= target:
                return True
            self._urgent += 1
            self._condition.notify_all()  # commit now, no gathering wait
            try:
                return self._condition.wait_for(lambda: self._done >= target, timeout_s)
            finally:
                self._urgent -= 1

    def close(self) -> None:
        with self._condition:
            self._closing = True
            self._condition.notify_all()
        self._thread.join()

    def _run(self) -> None:
        while True:
            with self._condition:
                while not self._queue and not self._closing:
                    self._condition.wait()
                if not self._queue:
                    return
                if not self._closing and self._urgent == 0:
                    # Let the rest of this burst queue up: one commit for all of it.
                    self._condition.wait_for(lambda: self._urgent > 0, GROUP_COMMIT_WAIT_S)
                batch, self._queue = self._queue, []
                self._urgent -= sum(1 for _table, _row, future in batch if future is not None)
            try:
                self._commit(batch)
            except Exception:  # the thread must outlive any surprise; the rows are logged
                log.exception("database writer: a batch of %d row(s) failed", len(batch))
                for _table, _row, future in batch:
                    _resolve(future, RuntimeError("database writer failed"))
            with self._condition:
                self._done += len(batch)
                self.batches += 1
                self._condition.notify_all()

    def _commit(self, batch: list[tuple[Any, dict[str, Any], Future[None] | None]]) -> None:
        by_table: dict[Any, list[dict[str, Any]]] = {}
        for table, row, _future in batch:
            by_table.setdefault(table, []).append(row)
        try:
            with self._engine.begin() as connection:
                for table, rows in by_table.items():
                    connection.execute(table, rows)
        except SQLAlchemyError:
            for table, row, future in batch:
                self._commit_one(table, row, future)
            return
        for _table, _row, future in batch:
            _resolve(future)

    def _commit_one(self, table: Any, row: dict[str, Any], future: Future[None] | None) -> None:
        try:
            with self._engine.begin() as connection:
                connection.execute(table, [row])
        except IntegrityError as error:
            _resolve(future, error)
            # a journal row already stored (a recovery ran first) is no loss
        except SQLAlchemyError as error:
            self.failed_rows += 1
            if future is not None:
                _resolve(future, error)
                return
            log.error(
                "journal record %s #%s not stored in the database (%s); "
                "the session's journal file keeps it",
                row.get("session_id"), row.get("seq"), type(error).__name__,
            )
        else:
            _resolve(future)


TEAM_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9 _.-]{0,39}$")
TEAM_HINT = "1-40 letters, digits, spaces, '.', '_' or '-'"
NOTE_MAX_CHARS = 10_000


def _note_text(text: str) -> str:
    text = text.strip()
    if not text:
        raise StorageError("a note cannot be empty", hint="type the note, then save")
    if len(text) > NOTE_MAX_CHARS:
        raise StorageError(f"a note is limited to {NOTE_MAX_CHARS} characters")
    return text


def _visible_to(clinician: Clinician) -> Any:
    """SQL condition: the patient is the clinician's, or their team's."""
    mine = Patient.clinician_id == clinician.id
    if clinician.team:
        return or_(mine, Patient.team == clinician.team)
    return mine


def _patient_view(db: Session, row: Patient) -> PatientView:
    owner = db.get(Clinician, row.clinician_id) if row.clinician_id else None
    return PatientView(row.id, row.code, row.created_at, row.clinician_id,
                       owner.username if owner else None, row.team)


def _note_view(db: Session, row: NoteRow) -> NoteView:
    author = db.get(Clinician, row.clinician_id) if row.clinician_id else None
    return NoteView(row.id, row.session_id, row.clinician_id,
                    author.username if author else None, row.text, row.created_at,
                    row.updated_at)


def _view(row: SessionRow, patient_code: str, clinician_name: str | None = None) -> SessionView:
    return SessionView(
        id=row.id,
        patient_code=patient_code,
        task_name=row.task_name,
        language=row.language,
        status=row.status,
        end_reason=row.end_reason,
        created_at=row.created_at,
        started_at=row.started_at,
        ended_at=row.ended_at,
        result=json.loads(row.result_json) if row.result_json else None,
        paired=row.tablet_token_hash is not None,
        clinician_name=clinician_name,
        adaptation=json.loads(row.adaptation_json) if row.adaptation_json else None,
    )


def _sqlite_pragmas(dbapi_connection: Any, _record: Any) -> None:
    cursor = dbapi_connection.cursor()
    cursor.execute("PRAGMA journal_mode=WAL")
    # WAL + NORMAL: a killed process loses no committed row (only a power cut could).
    cursor.execute("PRAGMA synchronous=NORMAL")
    cursor.execute("PRAGMA foreign_keys=ON")
    cursor.close()


def _resolve(future: Future[None] | None, error: BaseException | None = None) -> None:
    """Settle a caller's future; one its caller gave up on (cancelled) is left alone —
    the row is committed all the same."""
    if future is None or future.done():
        return
    try:
        if error is None:
            future.set_result(None)
        else:
            future.set_exception(error)
    except InvalidStateError:  # cancelled in between
        pass


def _answer_row(
    session_id: str, component: str, act: str | None, value: str | None, attempt: int,
    modality: str,
) -> dict[str, Any]:
    return {
        "session_id": session_id,
        "component": _clip(component, 80),
        "act": None if act is None else _clip(act, 80),
        "value": value,
        "attempt": attempt,
        "modality": _clip(modality, 16),
        "at": utcnow(),
    }


def _clip(text: str, length: int) -> str:
    """A value cut to its column's length (PostgreSQL refuses longer ones; SQLite does not)."""
    return text if len(text) <= length else text[: length - 1] + "…"


def _record_time(record: Mapping[str, Any]) -> datetime:
    """When a journal record was written (its ``at``, epoch seconds), else now."""
    at = record.get("at")
    if isinstance(at, int | float) and not isinstance(at, bool):
        try:
            return datetime.fromtimestamp(float(at), UTC).replace(tzinfo=None)
        except (OverflowError, OSError, ValueError):
            pass
    return utcnow()


def _safe_url(url: str) -> str:
    """The URL without its password (for messages)."""
    return re.sub(r"://([^:/@]+):[^@]*@", r"://\1:***@", url)


def recover_journals(store: Store, config: Any, session_ids: Sequence[str]) -> int:
    """Copy into the database the journal records of ``session_ids`` (sessions a stopped
    server left live) that only their journal files hold; how many were copied."""
    from hriplan.errors import JournalError
    from hriplan.execution.journal import read_journal

    copied = 0
    for session_id in session_ids:
        path = config.journal_dir / f"{session_id}.jsonl"
        if not path.is_file():
            continue
        try:
            records = read_journal(path).records
        except JournalError as error:
            log.error("journal of session %s not recovered: %s", session_id, error)
            continue
        copied += store.recover_journal(session_id, records)
    if copied:
        log.warning("%d journal record(s) recovered from the journal files", copied)
    return copied
