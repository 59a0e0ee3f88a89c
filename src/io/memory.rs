//! How much memory this process may still take: the smallest of what the
//! system has free (`MemAvailable`), what the address-space limit leaves
//! (`ulimit -v`: the limit less the address space already mapped) and
//! what the control group's `memory.max` leaves (less its
//! `memory.current`). A check against the system's free memory alone
//! passes under a container limit and then aborts; each limit that cannot
//! be read (another OS, no cgroup v2) is left out, and None means none
//! could be read.

/// The memory budget, bytes (see the module docs).
#[must_use]
pub fn available_bytes() -> Option<u64> {
    [mem_available(), address_space_left(), cgroup_left()]
        .into_iter()
        .flatten()
        .min()
}

/// Linux: /proc/meminfo's MemAvailable.
fn mem_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    kib_field(&text, "MemAvailable:")
}

/// `ulimit -v`: /proc/self/limits's "Max address space" less /proc/self/
/// status's VmSize (None when unlimited).
fn address_space_left() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits.lines().find(|l| l.starts_with("Max address space"))?;
    // "Max address space   <soft>   <hard>   bytes"
    let soft = line.split_whitespace().nth(3)?;
    let limit: u64 = soft.parse().ok()?;
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let used = kib_field(&status, "VmSize:").unwrap_or(0);
    Some(limit.saturating_sub(used))
}

/// The control group's limit less its use: cgroup v2's memory.max and
/// memory.current, else v1's memory.limit_in_bytes and usage_in_bytes
/// (None when unlimited or not readable).
fn cgroup_left() -> Option<u64> {
    let cgroup = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let read = |path: std::path::PathBuf| -> Option<u64> { std::fs::read_to_string(path).ok()?.trim().parse().ok() };
    let root = std::path::Path::new("/sys/fs/cgroup");
    // v1: "N:memory:/path"; v2: "0::/path".
    let v1 = cgroup
        .lines()
        .find_map(|l| l.split_once(":memory:").map(|(_, p)| p.trim_start_matches('/')))
        .and_then(|p| {
            let dir = root.join("memory").join(p);
            let limit = read(dir.join("memory.limit_in_bytes"))?;
            Some(limit.saturating_sub(read(dir.join("memory.usage_in_bytes")).unwrap_or(0)))
        });
    let v2 = cgroup.lines().find_map(|l| l.strip_prefix("0::")).and_then(|p| {
        let dir = root.join(p.trim_start_matches('/'));
        let max = read(dir.join("memory.max"))?;
        Some(max.saturating_sub(read(dir.join("memory.current")).unwrap_or(0)))
    });
    // v1 reports "no limit" as a huge number: min() leaves it out.
    [v1, v2].into_iter().flatten().min()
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
    fn fields_are_read_in_bytes() {
        let text = "MemTotal:  100 kB\nMemAvailable:   2048 kB\n";
        assert_eq!(kib_field(text, "MemAvailable:"), Some(2 << 20));
        assert_eq!(kib_field(text, "Missing:"), None);
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn the_budget_is_at_most_the_free_memory() {
        let free = mem_available().unwrap();
        assert!(available_bytes().unwrap() <= free);
    }
}
