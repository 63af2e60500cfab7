"""Patient profiles: one interaction profile per patient (learned from their sessions,
reset by a clinician), and on each session whether and how it was adapted to its patient
and the last journal record its patient's profile has learned.

Existing databases: every patient starts without a profile and every session keeps
``adaptation_json`` and ``profile_seq`` empty (sessions run before profiles existed were
not adapted, and are not learned afterwards); nothing else changes.

Revision ID: 0005
Revises: 0004
Create Date: 2026-12-23
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0005"
down_revision = "0004"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "patient_profiles",
        sa.Column("patient_id", sa.Integer(), sa.ForeignKey("patients.id"), primary_key=True),
        sa.Column("profile_json", sa.Text(), nullable=False),
        sa.Column("sessions", sa.Integer(), nullable=False),
        sa.Column("updated_at", sa.DateTime(), nullable=False),
    )
    op.add_column("sessions", sa.Column("adaptation_json", sa.Text(), nullable=True))
    op.add_column("sessions", sa.Column("profile_seq", sa.Integer(), nullable=True))


def downgrade() -> None:
    # SQLite (3.35+) drops a column in place; batch mode would rebuild the table.
    with op.batch_alter_table("sessions") as batch:
        batch.drop_column("profile_seq")
        batch.drop_column("adaptation_json")
    op.drop_table("patient_profiles")
