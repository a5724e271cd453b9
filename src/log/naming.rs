//! Run file names and UTC time stamps (formatted by hand from `SystemTime`, no date crate).

use std::time::{SystemTime, UNIX_EPOCH};

/// Calendar date and time of day in UTC.
struct UtcParts {
    year: i64,
    month: u32,
    day: u32,
    hour: u32,
    minute: u32,
    second: u32,
}

/// Splits a time into UTC calendar parts; times before 1970 clamp to the epoch.
fn utc_parts(t: SystemTime) -> UtcParts {
    let secs = t.duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0) as i64;
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    // Howard Hinnant's civil_from_days: days since 1970-01-01 -> (y, m, d), proleptic Gregorian.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let month = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let year = yoe + era * 400 + i64::from(month <= 2);
    UtcParts { year, month, day, hour: (rem / 3600) as u32, minute: (rem / 60 % 60) as u32, second: (rem % 60) as u32 }
}

/// Compact UTC stamp for file names, e.g. `20261213T154300Z`.
pub fn utc_compact(t: SystemTime) -> String {
    let p = utc_parts(t);
    format!("{:04}{:02}{:02}T{:02}{:02}{:02}Z", p.year, p.month, p.day, p.hour, p.minute, p.second)
}

/// ISO 8601 UTC time, e.g. `2026-12-13T15:43:00Z`.
pub fn utc_iso8601(t: SystemTime) -> String {
    let p = utc_parts(t);
    format!("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}Z", p.year, p.month, p.day, p.hour, p.minute, p.second)
}

/// Nanoseconds since the Unix epoch (MCAP log times); 0 before 1970, saturating far ahead.
pub fn unix_time_ns(t: SystemTime) -> u64 {
    t.duration_since(UNIX_EPOCH).map(|d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)).unwrap_or(0)
}

/// Run file stem `<task>-<algo>-s<seed>-<UTC stamp>`, e.g. `hopper-deoc-s3-20261213T154300Z`.
pub fn run_file_stem(task: &str, algo: &str, seed: u64, utc_time: SystemTime) -> String {
    format!("{task}-{algo}-s{seed}-{}", utc_compact(utc_time))
}

/// The file stem of part `part` (from 1) of a run: `<stem>` for the first, `<stem>.part<N>` for
/// the parts a resumed run writes (MCAP files are not appendable after their summary).
pub fn part_file_stem(run_stem: &str, part: u32) -> String {
    if part <= 1 {
        run_stem.to_string()
    } else {
        format!("{run_stem}.part{part}")
    }
}

/// Splits a run file name `<stem>.mcap` / `<stem>.part<N>.mcap` into the run stem and the part
/// number (1 for the first part); `None` if it is not an `.mcap` file.
pub fn split_part_file_name(file_name: &str) -> Option<(String, u32)> {
    let stem = file_name.strip_suffix(".mcap")?;
    if let Some((run, n)) = stem.rsplit_once(".part") {
        if let Ok(n) = n.parse::<u32>() {
            if n >= 2 && !run.is_empty() {
                return Some((run.to_string(), n));
            }
        }
    }
    Some((stem.to_string(), 1))
}
