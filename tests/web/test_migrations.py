"""Alembic migrations, on SQLite and on a real PostgreSQL server: an empty database is
built to exactly the models' schema; a database made before migrations existed is
stamped, upgraded, and keeps its data; ``hriplan serve``'s app upgrades at start."""

from __future__ import annotations

import json
from datetime import timedelta
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("sqlalchemy")
pytest.importorskip("alembic")

from sqlalchemy import MetaData, create_engine, insert, inspect
from sqlalchemy.engine import Engine

from hriplan.web import migrations
from hriplan.web.storage import Base, Store, utcnow


def _schema_differences(engine: Engine) -> list[Any]:
    from alembic.autogenerate import compare_metadata
    from alembic.runtime.migration import MigrationContext

    with engine.connect() as connection:
        return list(compare_metadata(MigrationContext.configure(connection), Base.metadata))


#: Columns revisions 0004 (access and audit) and 0005 (profiles) add to existing tables.
REVISION_0004_COLUMNS = {"clinicians": ("active", "team"), "patients": ("clinician_id", "team")}
REVISION_0005_COLUMNS = {"sessions": ("adaptation_json", "profile_seq")}
#: Tables revisions 0003, 0004 and 0005 create.
LATER_TABLES = ("browser_sessions", "session_notes", "audit_log", "patient_profiles")


def _pre_migration_schema(engine: Engine) -> MetaData:
    """The tables as ``create_all`` made them before migrations (revision 0001)."""
    old = MetaData()
    for table in Base.metadata.sorted_tables:
        if table.name in LATER_TABLES:
            continue
        copy = table.to_metadata(old)
        added = (*REVISION_0004_COLUMNS.get(table.name, ()),
                 *REVISION_0005_COLUMNS.get(table.name, ()))
        for column in added:
            copy._columns.remove(copy.c[column])
        for index in list(copy.indexes):
            if index.name == "ux_journal_session_seq":  # added by revision 0002
                copy.indexes.discard(index)
    old.create_all(engine)
    return old


def test_an_empty_database_is_migrated_to_the_models_schema(db_url: str) -> None:
    store = Store(db_url)
    try:
        assert migrations.current(store.engine) == migrations.head()
        assert _schema_differences(store.engine) == []
        tables = set(inspect(store.engine).get_table_names())
        assert {"clinicians", "patients", "sessions", "answers", "journal", "tasks",
                "settings", "alembic_version"} <= tables
    finally:
        store.close()
    again = Store(db_url)  # opening an up-to-date database changes nothing
    try:
        assert migrations.current(again.engine) == migrations.head()
    finally:
        again.close()


def test_a_pre_migration_database_is_upgraded_and_keeps_its_data(db_url: str) -> None:
    engine = create_engine(db_url)
    tables = _pre_migration_schema(engine).tables
    now = utcnow()
    with engine.begin() as connection:
        connection.execute(insert(tables["clinicians"]).values(
            id=1, username="dr-old", password_hash="x", is_admin=True, created_at=now))
        connection.execute(insert(tables["patients"]).values(
            id=1, code="P-OLD", created_at=now, created_by=1))
        connection.execute(insert(tables["sessions"]).values(
            id="s-old", patient_id=1, clinician_id=1, task_name="barthel", task_yaml="x",
            language="en", status="finished", created_at=now,
            pairing_expires_at=now + timedelta(minutes=1)))
        connection.execute(insert(tables["answers"]).values(
            session_id="s-old", component="feeding", act="q", value="independent",
            attempt=1, modality="touch", at=now))
        for seq in (1, 2, 2):  # a record stored twice: the upgrade keeps one
            connection.execute(insert(tables["journal"]).values(
                session_id="s-old", seq=seq, kind="plan", at=now,
                payload_json=json.dumps({"seq": seq})))
    assert "alembic_version" not in inspect(engine).get_table_names()
    engine.dispose()

    store = Store(db_url)
    try:
        assert migrations.current(store.engine) == migrations.head()
        assert _schema_differences(store.engine) == []
        clinician = store.clinician_by_name("dr-old")
        assert clinician is not None and clinician.is_admin
        assert [a.value for a in store.answers("s-old")] == ["independent"]
        assert [entry.seq for entry in store.journal("s-old")] == [1, 2]
        view = store.session_view("s-old")
        assert view is not None and view.patient_code == "P-OLD"
    finally:
        store.close()


def test_the_server_upgrades_the_schema_when_it_starts(tmp_path: Path) -> None:
    pytest.importorskip("fastapi")
    from hriplan.web.app import build_app
    from hriplan.web.config import WebConfig

    config = WebConfig(data_dir=tmp_path / "data")
    config.data_dir.mkdir()
    engine = create_engine(config.database_url)
    _pre_migration_schema(engine)
    engine.dispose()
    app = build_app(config)
    try:
        assert migrations.current(app.state.store.engine) == migrations.head()
    finally:
        app.state.store.close()


def test_an_unreachable_database_is_a_clear_error(tmp_path: Path) -> None:
    from hriplan.errors import HriplanError

    with pytest.raises(HriplanError) as raised:
        Store(f"sqlite:///{tmp_path / 'missing-folder' / 'hriplan.db'}")
    assert "database" in str(raised.value)
    with pytest.raises(HriplanError) as bad_url:
        Store("nosuchdb://somewhere/x")
    assert "database URL" in str(bad_url.value)
