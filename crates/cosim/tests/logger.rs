//! The FMI logger callback, called through its C function pointer as an FMU would: NULL
//! instance name, category and message, any status (fmi2Pending, out-of-range values),
//! printf formats with arguments, huge messages, terminal escape codes, and a `log`
//! implementation that panics. Nothing crashes; every message arrives at the `log` crate
//! bounded and escaped, with the instance name as target.

use std::{
    ffi::{c_int, c_void, CString},
    ptr::null,
    sync::Mutex,
};

use cosim::import::logger::{logger_callback, max_message_bytes, Environment, KEPT_MESSAGES};

struct Capture {
    records: Mutex<Vec<(log::Level, String, String)>>,
}

static CAPTURE: Capture = Capture {
    records: Mutex::new(Vec::new()),
};

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        let message = r.args().to_string();
        if message.contains("PANIC NOW") {
            panic!("a log implementation that panics");
        }
        if let Ok(mut records) = self.records.lock() {
            records.push((r.level(), r.target().to_owned(), message));
        }
    }
    fn flush(&self) {}
}

fn take_records() -> Vec<(log::Level, String, String)> {
    std::mem::take(&mut *CAPTURE.records.lock().unwrap())
}

#[test]
fn the_logger_callback_survives_whatever_an_fmu_passes() {
    log::set_logger(&CAPTURE).unwrap();
    log::set_max_level(log::LevelFilter::Trace);
    let log = logger_callback();
    let environment = Environment::new("grid");
    let env = &environment as *const Environment as *mut c_void;
    let name = c"fmu-side-name".as_ptr();
    let category = c"logEvents".as_ptr();
    let s = c"%s".as_ptr();

    // SAFETY (all calls): the arguments are what the FMI 2.0 logger may be given; the
    // strings are NUL-terminated and alive.
    unsafe {
        // Everything NULL, fmi2Pending.
        log(std::ptr::null_mut(), null(), 5, null(), null());
        // No environment: the FMU's instance name is the target; out-of-range statuses.
        log(
            std::ptr::null_mut(),
            name,
            99,
            category,
            s,
            c"hello".as_ptr(),
        );
        log(
            env,
            null(),
            // -3 in the C enum's unsigned representation.
            (-3i32) as u32,
            null(),
            c"%d items of %s, %.2f".as_ptr(),
            42 as c_int,
            c"x".as_ptr(),
            0.5f64,
        );
        // Terminal escape codes and control characters in message and category.
        log(
            env,
            name,
            1,
            c"cat\x1b[31m".as_ptr(),
            s,
            c"red\x1b[0m\x07bell\nline".as_ptr(),
        );
        // A 1 MiB message.
        let huge = CString::new(vec![b'a'; 1 << 20]).unwrap();
        log(env, name, 3, category, s, huge.as_ptr());
        // A '%' in the message through "%s" stays a '%'.
        log(env, name, 0, category, s, c"100 % sure".as_ptr());
        // A panicking `log` implementation does not unwind into the caller.
        log(env, name, 0, category, s, c"PANIC NOW".as_ptr());
        log(env, name, 4, category, s, c"after the panic".as_ptr());
    }

    let records = take_records();
    let find = |needle: &str| {
        records
            .iter()
            .find(|(_, _, m)| m.contains(needle))
            .unwrap_or_else(|| panic!("no record with {needle:?} in {records:#?}"))
            .clone()
    };
    assert_eq!(
        find("(no message)"),
        (
            log::Level::Info,
            "(unnamed FMU)".into(),
            "(pending) (no message)".into()
        )
    );
    assert_eq!(
        find("hello"),
        (
            log::Level::Warn,
            "fmu-side-name".into(),
            "[logEvents] (status 99) hello".into()
        )
    );
    let (_, target, m) = find("42 items");
    assert_eq!(
        (target.as_str(), m.as_str()),
        ("grid", "(status -3) 42 items of x, 0.50")
    );
    let (level, _, m) = find("red");
    assert_eq!(level, log::Level::Warn);
    assert_eq!(m, "[cat\\u{1b}[31m] red\\u{1b}[0m\\u{7}bell\\nline");
    let (level, _, m) = find("aaaa");
    assert_eq!(level, log::Level::Error);
    assert!(m.ends_with(" [message cut]"), "{}", &m[m.len() - 40..]);
    let kept = m
        .trim_start_matches("[logEvents] ")
        .trim_end_matches(" [message cut]");
    assert!(kept.bytes().all(|b| b == b'a'), "{kept}");
    assert_eq!(kept.len(), max_message_bytes());
    assert!(max_message_bytes() < 1 << 16);
    assert_eq!(find("sure").2, "[logEvents] 100 % sure");
    assert_eq!(find("after the panic").0, log::Level::Error);
    for (_, target, m) in &records {
        assert!(
            !m.chars().any(char::is_control) && !target.chars().any(char::is_control),
            "{m:?}"
        );
    }
    // The environment kept the messages given with it (for programs without a `log`
    // logger, such as the Python package), in order, at most KEPT_MESSAGES of them.
    let (kept, dropped) = environment.take_messages();
    let texts: Vec<&str> = kept.iter().map(|m| m.text.as_str()).collect();
    assert_eq!(dropped, 0);
    assert!(texts[0].ends_with("42 items of x, 0.50"), "{texts:?}");
    let last = kept.last().unwrap();
    assert_eq!(
        (last.instance.as_str(), last.level, last.text.as_str()),
        ("grid", log::Level::Error, "[logEvents] after the panic")
    );
    assert!(environment.take_messages().0.is_empty(), "taken once");
    for i in 0..KEPT_MESSAGES + 10 {
        let text = CString::new(format!("message {i}")).unwrap();
        // SAFETY: as above.
        unsafe { log(env, name, 1, category, s, text.as_ptr()) };
    }
    let (kept, dropped) = environment.take_messages();
    assert_eq!((kept.len(), dropped), (KEPT_MESSAGES, 10));
    assert_eq!(kept[0].text, "[logEvents] message 10");
}
