//! The Slurm executor: a job-array batch script whose task `i` runs the lines of array task
//! `i` of the plan with this same binary (`aerosens database run-task DIR --task i`), submitted
//! with `sbatch`. Scheduling, retries and resources are Slurm's; the database folder (on a
//! file system the nodes share) is the only channel back.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::DatabaseError;
use super::plan::Plan;

/// The batch script's file name inside a database folder.
pub const SCRIPT_FILE: &str = "database.sbatch";

/// `sbatch` on the `PATH`, or a bad-input error saying what to do without it.
pub fn find_sbatch() -> Result<PathBuf, DatabaseError> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .map(|folder| folder.join("sbatch"))
        .find(|candidate| candidate.is_file())
        .ok_or_else(|| {
            DatabaseError::Input(
                "--executor slurm: `sbatch` is not on the PATH (install Slurm's client \
                 commands, or use --executor local)"
                    .to_owned(),
            )
        })
}

/// Refuses a database folder whose path would break the batch script: the path goes into its
/// `#SBATCH --output` line as written, where a newline would start a shell command, a space
/// or a quote would end or open the argument, `%` would be read as a file-name pattern and a
/// backslash turns the patterns off.
pub fn check_folder(dir: &Path) -> Result<(), DatabaseError> {
    let absolute = std::path::absolute(dir).map_err(|e| DatabaseError::io(dir, e))?;
    let unsafe_char = |c: char| c.is_control() || c.is_whitespace() || "\"'%\\".contains(c);
    if let Some(c) = absolute.to_string_lossy().chars().find(|&c| unsafe_char(c)) {
        return Err(DatabaseError::Input(format!(
            "--out {dir:?}: holds {c:?}; the database folder's path goes into the #SBATCH \
             lines of the Slurm job script, so it must not hold a space, a quote, '%', a \
             backslash, a newline or another control character"
        )));
    }
    Ok(())
}

/// The job-array script for the database in `dir` (an absolute path), running `exe`.
pub fn batch_script(plan: &Plan, dir: &Path, exe: &Path) -> String {
    let s = &plan.slurm;
    let tasks = plan.task_count();
    let limit = s.max_running.map_or(String::new(), |n| format!("%{n}"));
    let partition = s
        .partition
        .as_ref()
        .map_or(String::new(), |p| format!("#SBATCH --partition={p}\n"));
    let quote = |p: &Path| format!("'{}'", p.display().to_string().replace('\'', r"'\''"));
    format!(
        "#!/bin/sh\n\
         # aerosens database `{name}`: {points} points in {lines} lines, {tasks} array tasks of \
         {per} line(s) each.\n\
         # Each task runs its lines' points in order and writes each point's folder under\n\
         # points/; `aerosens database collect` merges them and lists what is missing.\n\
         #SBATCH --job-name=aerosens-{name}\n\
         #SBATCH --array=0-{last}{limit}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task={threads}\n\
         #SBATCH --mem={mem}\n\
         #SBATCH --time={time}\n\
         {partition}\
         #SBATCH --output={log}/%A_%a.out\n\
         exec {exe} database run-task {dir} --task \"$SLURM_ARRAY_TASK_ID\"\n",
        name = plan.name,
        points = plan.points.len(),
        lines = plan.lines.len(),
        per = s.lines_per_task,
        last = tasks - 1,
        threads = plan.threads_per_point,
        mem = s.mem,
        time = s.time,
        log = dir.join("slurm").display(),
        exe = quote(exe),
        dir = quote(dir),
    )
}

/// Writes the batch script into `dir` (made absolute) and submits it with `sbatch`, the
/// whole array or only `tasks`; returns the job id `sbatch --parsable` printed.
pub fn submit(dir: &Path, plan: &Plan, tasks: Option<&[usize]>) -> Result<String, DatabaseError> {
    let sbatch = find_sbatch()?;
    check_folder(dir)?;
    let dir = std::path::absolute(dir).map_err(|e| DatabaseError::io(dir, e))?;
    let exe = std::env::current_exe().map_err(|e| DatabaseError::io(&dir, e))?;
    let logs = dir.join("slurm");
    std::fs::create_dir_all(&logs).map_err(|e| DatabaseError::io(&logs, e))?;
    let script = dir.join(SCRIPT_FILE);
    super::write_atomically(&script, batch_script(plan, &dir, &exe).as_bytes())?;
    let mut command = Command::new(&sbatch);
    command.arg("--parsable");
    if let Some(tasks) = tasks {
        let list: Vec<String> = tasks.iter().map(usize::to_string).collect();
        let limit = plan
            .slurm
            .max_running
            .map_or(String::new(), |n| format!("%{n}"));
        command.arg(format!("--array={}{limit}", list.join(",")));
    }
    let output = command
        .arg(&script)
        .output()
        .map_err(|e| DatabaseError::Scheduler(format!("{}: {e}", sbatch.display())))?;
    if !output.status.success() {
        return Err(DatabaseError::Scheduler(format!(
            "sbatch {} failed ({}): {}",
            script.display(),
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        )));
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    let job = stdout
        .trim()
        .split(';')
        .next()
        .unwrap_or_default()
        .to_owned();
    let jobs = logs.join("jobs.txt");
    let mut known = std::fs::read_to_string(&jobs).unwrap_or_default();
    known += &format!("{job}\n");
    std::fs::write(&jobs, known).map_err(|e| DatabaseError::io(&jobs, e))?;
    Ok(job)
}
