//! The collector's SQLite database: studies (their designs, open or
//! closed), participants (a SHA-256 digest of each one's token) and
//! answers, one row per (study, participant, trial, scale).
//!
//! Durability: WAL with `synchronous=FULL`, so an acknowledged answer is in
//! the log on disk before the participant's page drops it from its outbox;
//! a SIGKILL (or a power cut) loses nothing acknowledged. Every write is one
//! transaction; a message's rows are stored all or none.
//!
//! Idempotency: the primary key (study, participant, trial, scale) and
//! `INSERT ... ON CONFLICT DO NOTHING`. A resend of a stored answer (same
//! row, byte for byte in its canonical JSON) is acknowledged as a duplicate;
//! a different value under a stored key is refused and the first one kept,
//! since a participant's session never answers a trial twice.

use anyhow::{Context, Result};
use rusqlite::{params, Connection, OptionalExtension, TransactionBehavior};
use sha2::{Digest, Sha256};
use std::path::Path;
use std::time::{Duration, SystemTime, UNIX_EPOCH};
use stylefilter::study::{Response, StudyDesign};

/// Schema migrations, applied in order at open; `schema_version` holds how
/// many ran. Append only: a released migration never changes.
const MIGRATIONS: &[&str] = &[
    // 1: the first schema.
    "CREATE TABLE settings (key TEXT PRIMARY KEY, value TEXT NOT NULL);
     CREATE TABLE studies (
       id TEXT PRIMARY KEY,
       design_json TEXT NOT NULL,
       open INTEGER NOT NULL DEFAULT 1,
       updated_unix_ms INTEGER NOT NULL
     );
     CREATE TABLE participants (
       study_id TEXT NOT NULL REFERENCES studies(id),
       participant_id TEXT NOT NULL,
       token_sha256 BLOB NOT NULL UNIQUE,
       session_key_sha256 BLOB NOT NULL,
       started_unix_ms INTEGER NOT NULL,
       PRIMARY KEY (study_id, participant_id)
     );
     CREATE TABLE answers (
       study_id TEXT NOT NULL,
       participant_id TEXT NOT NULL,
       trial_index INTEGER NOT NULL,
       scale TEXT NOT NULL,
       row_json TEXT NOT NULL,
       received_unix_ms INTEGER NOT NULL,
       PRIMARY KEY (study_id, participant_id, trial_index, scale),
       FOREIGN KEY (study_id, participant_id) REFERENCES participants(study_id, participant_id)
     );",
];

/// Why the database refused a request (the server turns each into a status).
#[derive(Debug, PartialEq)]
pub enum Refused {
    UnknownStudy,
    /// The study takes no new participants.
    Closed,
    /// The participant id started the study in another browser (another session key).
    ParticipantTaken,
    /// A different answer is already stored under this key.
    Conflict {
        trial_index: u32,
        scale: String,
    },
}

pub struct Db {
    conn: Connection,
}

pub struct StudyRow {
    pub design: StudyDesign,
}

pub struct StudySummary {
    pub id: String,
    pub open: bool,
    pub participants: u64,
    pub answers: u64,
}

/// What storing a message did.
#[derive(Debug, PartialEq)]
pub struct Stored {
    pub stored: usize,
    pub duplicates: usize,
}

/// How a design registration went.
#[derive(Debug, PartialEq)]
pub enum Registered {
    Created,
    Updated,
    Unchanged,
}

fn now_unix_ms() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as i64)
}

/// A fresh 128-bit secret as 32 hex digits.
pub fn random_token() -> Result<String> {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes).map_err(|e| anyhow::anyhow!("no OS randomness: {e}"))?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}

pub fn sha256(text: &str) -> [u8; 32] {
    Sha256::digest(text.as_bytes()).into()
}

/// Equality whose time does not depend on where the inputs differ.
pub fn same_digest(a: &[u8; 32], b: &[u8; 32]) -> bool {
    a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

impl Db {
    /// Opens (creating if needed) and migrates the database at `path`.
    pub fn open(path: &Path) -> Result<Db> {
        let conn = Connection::open(path)
            .with_context(|| format!("opening the database {}", path.display()))?;
        // Another process (`collect close`, `collect export`) may hold the
        // write lock for a moment: wait for it rather than fail.
        conn.busy_timeout(Duration::from_secs(10))?;
        let mode: String = conn.query_row("PRAGMA journal_mode=WAL", [], |r| r.get(0))?;
        anyhow::ensure!(
            mode.eq_ignore_ascii_case("wal"),
            "{}: SQLite refused WAL mode (journal mode is {mode})",
            path.display()
        );
        conn.execute_batch("PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON;")?;
        let mut db = Db { conn };
        db.migrate()
            .with_context(|| format!("migrating {}", path.display()))?;
        Ok(db)
    }

    fn migrate(&mut self) -> Result<()> {
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)?;
        tx.execute_batch("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL)")?;
        let version: Option<i64> = tx
            .query_row("SELECT version FROM schema_version", [], |r| r.get(0))
            .optional()?;
        let version = version.unwrap_or(0);
        anyhow::ensure!(
            version as usize <= MIGRATIONS.len(),
            "schema version {version} is newer than this build knows ({}): use a newer stylefilter",
            MIGRATIONS.len()
        );
        for sql in &MIGRATIONS[version as usize..] {
            tx.execute_batch(sql)?;
        }
        tx.execute("DELETE FROM schema_version", [])?;
        tx.execute(
            "INSERT INTO schema_version (version) VALUES (?1)",
            [MIGRATIONS.len() as i64],
        )?;
        tx.commit()?;
        Ok(())
    }

    pub fn schema_version(&self) -> Result<i64> {
        Ok(self
            .conn
            .query_row("SELECT version FROM schema_version", [], |r| r.get(0))?)
    }

    /// The owner token: made on first use and kept in the database (whoever
    /// can read the file can read the answers anyway), so each start prints
    /// the same one.
    pub fn owner_token(&mut self) -> Result<String> {
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)?;
        let existing: Option<String> = tx
            .query_row(
                "SELECT value FROM settings WHERE key = 'owner_token'",
                [],
                |r| r.get(0),
            )
            .optional()?;
        let token = match existing {
            Some(t) => t,
            None => {
                let t = random_token()?;
                tx.execute(
                    "INSERT INTO settings (key, value) VALUES ('owner_token', ?1)",
                    [&t],
                )?;
                t
            }
        };
        tx.commit()?;
        Ok(token)
    }

    /// Stores `design` (validated by the caller) under its id.
    pub fn put_study(&mut self, design: &StudyDesign) -> Result<Registered> {
        let json = design.to_json();
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)?;
        let old: Option<String> = tx
            .query_row(
                "SELECT design_json FROM studies WHERE id = ?1",
                [&design.id],
                |r| r.get(0),
            )
            .optional()?;
        let outcome = match old {
            Some(o) if o == json => Registered::Unchanged,
            Some(_) => {
                tx.execute(
                    "UPDATE studies SET design_json = ?2, updated_unix_ms = ?3 WHERE id = ?1",
                    params![design.id, json, now_unix_ms()],
                )?;
                Registered::Updated
            }
            None => {
                tx.execute(
                    "INSERT INTO studies (id, design_json, open, updated_unix_ms) VALUES (?1, ?2, 1, ?3)",
                    params![design.id, json, now_unix_ms()],
                )?;
                Registered::Created
            }
        };
        tx.commit()?;
        Ok(outcome)
    }

    pub fn study(&self, id: &str) -> Result<Option<StudyRow>> {
        let json: Option<String> = self
            .conn
            .query_row("SELECT design_json FROM studies WHERE id = ?1", [id], |r| {
                r.get(0)
            })
            .optional()?;
        json.map(|json| {
            let design = StudyDesign::from_json(&format!("stored design of {id}"), &json)?;
            Ok(StudyRow { design })
        })
        .transpose()
    }

    pub fn studies(&self) -> Result<Vec<StudySummary>> {
        let mut stmt = self.conn.prepare(
            "SELECT id, open,
               (SELECT COUNT(*) FROM participants p WHERE p.study_id = s.id),
               (SELECT COUNT(*) FROM answers a WHERE a.study_id = s.id)
             FROM studies s ORDER BY id",
        )?;
        let rows = stmt.query_map([], |r| {
            Ok(StudySummary {
                id: r.get(0)?,
                open: r.get(1)?,
                participants: r.get::<_, i64>(2)? as u64,
                answers: r.get::<_, i64>(3)? as u64,
            })
        })?;
        Ok(rows.collect::<Result<_, _>>()?)
    }

    /// Opens or closes `id` to new participants (started ones may finish).
    pub fn set_open(&mut self, id: &str, open: bool) -> Result<Result<(), Refused>> {
        let n = self.conn.execute(
            "UPDATE studies SET open = ?2, updated_unix_ms = ?3 WHERE id = ?1",
            params![id, open, now_unix_ms()],
        )?;
        Ok(if n == 0 {
            Err(Refused::UnknownStudy)
        } else {
            Ok(())
        })
    }

    /// Starts (or, with the same session key, restarts) `participant_id`'s
    /// session and returns its new token. A restart replaces the token: the
    /// page asks again only when it never received the first answer (a
    /// lost response), so the old token was never used.
    pub fn register_participant(
        &mut self,
        study_id: &str,
        participant_id: &str,
        session_key: &str,
    ) -> Result<Result<String, Refused>> {
        let token = random_token()?;
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)?;
        let open: Option<bool> = tx
            .query_row("SELECT open FROM studies WHERE id = ?1", [study_id], |r| {
                r.get(0)
            })
            .optional()?;
        let Some(open) = open else {
            return Ok(Err(Refused::UnknownStudy));
        };
        let key_digest = sha256(session_key);
        let existing: Option<Vec<u8>> = tx
            .query_row(
                "SELECT session_key_sha256 FROM participants WHERE study_id = ?1 AND participant_id = ?2",
                [study_id, participant_id],
                |r| r.get(0),
            )
            .optional()?;
        match existing {
            Some(stored) => {
                let stored: [u8; 32] = stored.try_into().unwrap_or([0; 32]);
                if !same_digest(&stored, &key_digest) {
                    return Ok(Err(Refused::ParticipantTaken));
                }
                tx.execute(
                    "UPDATE participants SET token_sha256 = ?3 WHERE study_id = ?1 AND participant_id = ?2",
                    params![study_id, participant_id, sha256(&token).as_slice()],
                )?;
            }
            None if !open => return Ok(Err(Refused::Closed)),
            None => {
                tx.execute(
                    "INSERT INTO participants (study_id, participant_id, token_sha256, session_key_sha256, started_unix_ms)
                     VALUES (?1, ?2, ?3, ?4, ?5)",
                    params![
                        study_id,
                        participant_id,
                        sha256(&token).as_slice(),
                        key_digest.as_slice(),
                        now_unix_ms()
                    ],
                )?;
            }
        }
        tx.commit()?;
        Ok(Ok(token))
    }

    /// The participant `token` belongs to in `study_id`, if any. The lookup
    /// is by digest, so the token itself is never compared byte by byte.
    pub fn participant_for_token(&self, study_id: &str, token: &str) -> Result<Option<String>> {
        Ok(self
            .conn
            .query_row(
                "SELECT participant_id FROM participants WHERE study_id = ?1 AND token_sha256 = ?2",
                params![study_id, sha256(token).as_slice()],
                |r| r.get(0),
            )
            .optional()?)
    }

    /// Stores one message's rows (already validated against the design and
    /// the participant), all or none.
    pub fn store_answers(
        &mut self,
        study_id: &str,
        participant_id: &str,
        rows: &[Response],
    ) -> Result<Result<Stored, Refused>> {
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)?;
        let mut outcome = Stored {
            stored: 0,
            duplicates: 0,
        };
        let received = now_unix_ms();
        for row in rows {
            let json = serde_json::to_string(row)?;
            let inserted = tx.execute(
                "INSERT INTO answers (study_id, participant_id, trial_index, scale, row_json, received_unix_ms)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6)
                 ON CONFLICT DO NOTHING",
                params![study_id, participant_id, row.trial_index, row.scale, json, received],
            )?;
            if inserted == 1 {
                outcome.stored += 1;
                continue;
            }
            let stored: String = tx.query_row(
                "SELECT row_json FROM answers WHERE study_id = ?1 AND participant_id = ?2 AND trial_index = ?3 AND scale = ?4",
                params![study_id, participant_id, row.trial_index, row.scale],
                |r| r.get(0),
            )?;
            if stored != json {
                // Dropping `tx` rolls back the rows of this message stored so far.
                return Ok(Err(Refused::Conflict {
                    trial_index: row.trial_index,
                    scale: row.scale.clone(),
                }));
            }
            outcome.duplicates += 1;
        }
        tx.commit()?;
        Ok(Ok(outcome))
    }

    /// Every stored answer of `study_id`, by participant, trial and scale
    /// (the order the participant page's own export has for one participant).
    pub fn responses(&self, study_id: &str) -> Result<Vec<Response>> {
        let mut stmt = self.conn.prepare(
            "SELECT row_json FROM answers WHERE study_id = ?1 ORDER BY participant_id, trial_index, scale",
        )?;
        let texts = stmt.query_map([study_id], |r| r.get::<_, String>(0))?;
        let mut rows = Vec::new();
        for text in texts {
            let text = text?;
            rows.push(
                serde_json::from_str(&text).with_context(|| {
                    format!("a stored answer of {study_id} is not a response row")
                })?,
            );
        }
        Ok(rows)
    }
}
