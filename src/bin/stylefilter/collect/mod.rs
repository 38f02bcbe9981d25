//! `stylefilter collect`: a perception study online with no one else's
//! server. It serves the built page and an answers API on one origin and
//! keeps every answer in SQLite ([`db`]), checked against the study's design
//! ([`validate`]) and written only by its participant ([`server`]).
//!
//! - `collect --db answers.sqlite --design study.json`: register the design,
//!   serve, print the owner token and the participant link.
//! - `collect export --db answers.sqlite [--study ID] [--json]`: the tidy CSV
//!   (or JSON result file) the page exports, to stdout.
//! - `collect close|open --db answers.sqlite --study ID`: stop (or resume)
//!   taking new participants; works while the server runs.

pub mod db;
pub mod server;
pub mod validate;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use db::{Db, Registered};
use std::net::{IpAddr, SocketAddr};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use stylefilter::study::{design_to_fragment, write_csv, write_json, StudyDesign};

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct CollectArgs {
    #[command(subcommand)]
    command: Option<CollectCommand>,
    #[command(flatten)]
    serve: ServeArgs,
}

#[derive(Args)]
pub struct ServeArgs {
    /// The SQLite database of answers (created if missing).
    #[arg(long)]
    db: Option<PathBuf>,
    /// TCP port; 0 picks a free one (printed).
    #[arg(long, default_value_t = 8081)]
    port: u16,
    /// Address to listen on; 0.0.0.0 for participants on other machines.
    #[arg(long, default_value = "127.0.0.1")]
    host: IpAddr,
    /// The built app: a folder with study.html, www/ and pkg/ (bash
    /// scripts/build-web.sh). Default: the current folder.
    #[arg(long, default_value = ".")]
    app: PathBuf,
    /// Study designs to register (or update) before serving; participants
    /// get each one's printed link.
    #[arg(long = "design")]
    designs: Vec<PathBuf>,
    /// The URL participants reach this collector at (behind a proxy or a
    /// tunnel); default http://HOST:PORT/. Written into each design's
    /// collectorUrl that has none.
    #[arg(long)]
    public_url: Option<String>,
    /// A folder served read-only under /dataset/ (clips the designs name).
    #[arg(long)]
    dataset: Option<PathBuf>,
}

#[derive(Subcommand)]
pub enum CollectCommand {
    /// Write a study's answers as the page's tidy CSV (or JSON) to stdout.
    Export {
        #[arg(long)]
        db: PathBuf,
        /// The study id; may be left out when the database holds one study.
        #[arg(long)]
        study: Option<String>,
        /// The JSON result file instead of CSV.
        #[arg(long)]
        json: bool,
    },
    /// Take no new participants (started ones may finish).
    Close {
        #[arg(long)]
        db: PathBuf,
        #[arg(long)]
        study: String,
    },
    /// Take new participants again.
    Open {
        #[arg(long)]
        db: PathBuf,
        #[arg(long)]
        study: String,
    },
}

pub fn run(args: CollectArgs) -> Result<()> {
    match args.command {
        Some(CollectCommand::Export { db, study, json }) => {
            let db = open_existing(&db)?;
            let study = pick_study(&db, study)?;
            let rows = db.responses(&study)?;
            let text = if json {
                write_json(&rows)
            } else {
                write_csv(&rows)
            };
            use std::io::Write;
            std::io::stdout()
                .write_all(text.as_bytes())
                .context("writing to stdout")?;
            Ok(())
        }
        Some(CollectCommand::Close { db, study }) => set_open(&db, &study, false),
        Some(CollectCommand::Open { db, study }) => set_open(&db, &study, true),
        None => serve(args.serve),
    }
}

/// Opens a database that must already exist (reading or closing a study
/// must not create an empty one from a typo).
pub fn open_existing(path: &Path) -> Result<Db> {
    if !path.is_file() {
        bail!(
            "{}: no such database (stylefilter collect --db {} creates it)",
            path.display(),
            path.display()
        );
    }
    Db::open(path)
}

/// `study` or the only study of `db`.
pub fn pick_study(db: &Db, study: Option<String>) -> Result<String> {
    let studies = db.studies()?;
    match study {
        Some(id) if studies.iter().any(|s| s.id == id) => Ok(id),
        Some(id) => bail!(
            "no study {id:?} in the database (it holds: {})",
            names(&studies)
        ),
        None if studies.len() == 1 => Ok(studies[0].id.clone()),
        None => bail!(
            "the database holds {} studies ({}): name one with --study",
            studies.len(),
            names(&studies)
        ),
    }
}

fn names(studies: &[db::StudySummary]) -> String {
    if studies.is_empty() {
        return "none".into();
    }
    studies
        .iter()
        .map(|s| s.id.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

fn set_open(path: &Path, study: &str, open: bool) -> Result<()> {
    let mut db = open_existing(path)?;
    if db.set_open(study, open)?.is_err() {
        bail!("no study {study:?} in {}", path.display());
    }
    println!(
        "study {study} is {}",
        if open {
            "open to new participants"
        } else {
            "closed to new participants"
        }
    );
    Ok(())
}

fn serve(args: ServeArgs) -> Result<()> {
    let Some(db_path) = args.db else {
        bail!("collect needs --db FILE (the SQLite database of answers; created if missing)");
    };
    let mut db = Db::open(&db_path)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_io()
        .build()
        .context("starting the async runtime")?;
    let listener = runtime
        .block_on(tokio::net::TcpListener::bind(SocketAddr::new(
            args.host, args.port,
        )))
        .with_context(|| format!("listening on {}:{}", args.host, args.port))?;
    let bound = listener.local_addr()?;
    let public = match args.public_url {
        Some(u) if u.ends_with('/') => u,
        Some(u) => format!("{u}/"),
        None => format!("http://{bound}/"),
    };
    for path in &args.designs {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let mut design = StudyDesign::from_json(&path.display().to_string(), &text)?;
        if design.collector_url.is_none() {
            design.collector_url = Some(public.clone());
        }
        design.validate()?;
        match db.put_study(&design)? {
            Registered::Created => println!("registered study {}", design.id),
            Registered::Updated => println!("updated the design of study {}", design.id),
            Registered::Unchanged => {}
        }
    }
    if !args.app.join("pkg").join("stylefilter.js").is_file() {
        eprintln!(
            "warning: {} has no pkg/stylefilter.js: the study pages will not load until `bash scripts/build-web.sh` builds it (or pass --app)",
            args.app.display()
        );
    }
    let owner_token = db.owner_token()?;
    println!(
        "collecting into {} (schema version {})",
        db_path.display(),
        db.schema_version()?
    );
    println!("serving {} at {public}", args.app.display());
    println!("owner token: {owner_token}");
    for s in db.studies()? {
        let Some(row) = db.study(&s.id)? else {
            continue;
        };
        println!(
            "study {} ({}; {} participants, {} answers)",
            s.id,
            if s.open { "open" } else { "closed" },
            s.participants,
            s.answers
        );
        println!(
            "participant link: {public}study.html#s={}",
            design_to_fragment(&row.design)
        );
    }
    println!(
        "analysis view: {public}study.html#analyse (load from the collector with the owner token)"
    );
    let app = Arc::new(server::App {
        db: Mutex::new(db),
        owner_digest: db::sha256(&owner_token),
    });
    let router = server::router(app, args.app, args.dataset);
    runtime
        .block_on(async move { axum::serve(listener, router).await })
        .context("serving")?;
    Ok(())
}
