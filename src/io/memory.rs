//! How much memory this process may still take: the smallest of what the
//! system has free (`MemAvailable`), what the address-space limit leaves
//! (`ulimit -v`: the limit less the address space already mapped) and
//! what the control group's limit leaves (v2 `memory.max`, v1
//! `memory.limit_in_bytes`, at the process's group and every ancestor,
//! less the group's use without its reclaimable file cache). A check
//! against the system's free memory alone passes under a container limit
//! and then aborts; each limit that cannot be read (another OS, no such
//! file) is left out, and None means none could be read.

use std::path::{Path, PathBuf};

/// The memory budget, bytes (see the module docs).
#[must_use]
pub fn available_bytes() -> Option<u64> {
    let read = |p: &str| std::fs::read_to_string(p).ok();
    let meminfo = read("/proc/meminfo").and_then(|t| kib_field(&t, "MemAvailable:"));
    let address = read("/proc/self/limits").and_then(|limits| {
        let used = read("/proc/self/status").and_then(|s| kib_field(&s, "VmSize:"));
        address_space_left(&limits, used.unwrap_or(0))
    });
    let cgroup = read("/proc/self/cgroup").and_then(|c| cgroup_left(&c, Path::new("/sys/fs/cgroup")));
    [meminfo, address, cgroup].into_iter().flatten().min()
}

/// `ulimit -v` left: the soft "Max address space" of /proc/self/limits
/// text less `used_bytes` (None when unlimited).
fn address_space_left(limits: &str, used_bytes: u64) -> Option<u64> {
    let line = limits.lines().find(|l| l.starts_with("Max address space"))?;
    // "Max address space   <soft>   <hard>   bytes": the soft limit.
    let limit: u64 = line.split_whitespace().nth(3)?.parse().ok()?;
    Some(limit.saturating_sub(used_bytes))
}

/// The control group's limit left, from /proc/self/cgroup text and the
/// cgroup mount `root`: v1 ("N:memory:/path" under root/memory) or v2
/// ("0::/path" under root), the smallest over the group and its ancestors
/// that have a limit; None when none has.
fn cgroup_left(cgroup: &str, root: &Path) -> Option<u64> {
    let v1 = cgroup
        .lines()
        .find_map(|l| l.split_once(":memory:").map(|(_, p)| p.to_owned()))
        .and_then(|p| {
            smallest_left(
                &root.join("memory"),
                &p,
                ["memory.limit_in_bytes", "memory.usage_in_bytes", "total_inactive_file"],
            )
        });
    let v2 = cgroup
        .lines()
        .find_map(|l| l.strip_prefix("0::").map(str::to_owned))
        .and_then(|p| smallest_left(root, &p, ["memory.max", "memory.current", "inactive_file"]));
    [v1, v2].into_iter().flatten().min()
}

/// The smallest limit less use over `mount`/`group` and its ancestors up to
/// `mount` (a group path that does not exist there, as inside a container
/// whose own group is the mount, falls back to the mount itself). `files`:
/// the limit, the usage and memory.stat's reclaimable-cache key.
fn smallest_left(mount: &Path, group: &str, [limit, usage, cache]: [&str; 3]) -> Option<u64> {
    let number = |path: PathBuf| -> Option<u64> { std::fs::read_to_string(path).ok()?.trim().parse().ok() };
    let mut dir = mount.join(group.trim_start_matches('/'));
    if !dir.is_dir() {
        dir = mount.to_path_buf();
    }
    let mut best: Option<u64> = None;
    loop {
        if let Some(max) = number(dir.join(limit)) {
            let used = number(dir.join(usage)).unwrap_or(0);
            let reclaimable = std::fs::read_to_string(dir.join("memory.stat"))
                .ok()
                .and_then(|stat| stat_field(&stat, cache))
                .unwrap_or(0);
            let left = max.saturating_sub(used.saturating_sub(reclaimable));
            best = Some(best.map_or(left, |b| b.min(left)));
        }
        if dir == mount || !dir.pop() || !dir.starts_with(mount) {
            return best;
        }
    }
}

/// The value of a "key N" line of memory.stat.
fn stat_field(stat: &str, key: &str) -> Option<u64> {
    stat.lines()
        .find_map(|l| l.strip_prefix(key)?.strip_prefix(' ')?.trim().parse().ok())
}

/// The value of a "Name:   N kB" line, bytes.
fn kib_field(text: &str, name: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meminfo_and_the_address_space_limit_are_read() {
        let text = "MemTotal:  100 kB\nMemAvailable:   2048 kB\n";
        assert_eq!(kib_field(text, "MemAvailable:"), Some(2 << 20));
        assert_eq!(kib_field(text, "Missing:"), None);
        let unlimited = "Max stack size            8388608              unlimited            bytes\n\
                         Max address space         unlimited            unlimited            bytes\n";
        assert_eq!(address_space_left(unlimited, 0), None);
        let limited = "Max address space         1536000000           unlimited            bytes\n";
        assert_eq!(address_space_left(limited, 536_000_000), Some(1_000_000_000));
    }

    #[test]
    fn a_cgroup_limit_counts_use_without_cache_and_ancestors_limits() {
        let root = std::env::temp_dir().join(format!("lensbench-cgroup-{}", std::process::id()));
        let group = root.join("slice").join("job");
        std::fs::create_dir_all(&group).unwrap();
        let write = |dir: &Path, name: &str, text: &str| std::fs::write(dir.join(name), text).unwrap();
        // v2: the job may use 1000, uses 700 of which 300 is cache.
        write(&group, "memory.max", "1000\n");
        write(&group, "memory.current", "700\n");
        write(&group, "memory.stat", "anon 400\ninactive_file 300\n");
        assert_eq!(cgroup_left("0::/slice/job\n", &root), Some(600));
        // The slice above it allows less.
        write(&root.join("slice"), "memory.max", "500\n");
        assert_eq!(cgroup_left("0::/slice/job\n", &root), Some(500));
        // "max" is no limit; a group the mount does not have falls back to it.
        write(&group, "memory.max", "max\n");
        std::fs::remove_file(root.join("slice").join("memory.max")).unwrap();
        assert_eq!(cgroup_left("0::/slice/job\n", &root), None);
        assert_eq!(cgroup_left("0::/elsewhere\n", &root), None);
        // v1, inside a container: its own group is the mount.
        let v1 = root.join("memory");
        std::fs::create_dir_all(&v1).unwrap();
        write(&v1, "memory.limit_in_bytes", "2000\n");
        write(&v1, "memory.usage_in_bytes", "1500\n");
        write(&v1, "memory.stat", "cache 900\ntotal_inactive_file 800\n");
        assert_eq!(cgroup_left("4:memory:/docker/abc\n", &root), Some(1300));
        std::fs::remove_dir_all(&root).ok();
    }
}
