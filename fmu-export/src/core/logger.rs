//! Log categories, the debug-logging switch and message formatting. The call into the
//! importer's C logger itself is in `guard`, the only place that touches raw pointers.
#![forbid(unsafe_code)]

/// A log category declared in modelDescription.xml.
#[derive(Debug, Clone, Copy)]
pub struct CategoryInfo {
    pub name: &'static str,
    pub description: &'static str,
}

/// Declared categories; the index is a `Category`'s discriminant.
pub const CATEGORIES: [CategoryInfo; 6] = [
    CategoryInfo {
        name: "logEvents",
        description: "Events the model reports, such as leaving and re-entering its range of validity",
    },
    CategoryInfo { name: "logStatusWarning", description: "Calls that return fmi2Warning, and the model's warnings" },
    CategoryInfo { name: "logStatusDiscard", description: "Calls that return fmi2Discard" },
    CategoryInfo { name: "logStatusError", description: "Calls that return fmi2Error, with the reason" },
    CategoryInfo { name: "logStatusFatal", description: "Calls that return fmi2Fatal, with the reason" },
    CategoryInfo { name: "logAll", description: "Every call of the FMI API" },
];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Events = 0,
    StatusWarning = 1,
    StatusDiscard = 2,
    StatusError = 3,
    StatusFatal = 4,
    All = 5,
}

impl Category {
    pub fn name(self) -> &'static str {
        CATEGORIES[self as usize].name
    }
}

/// Which categories reach the importer's logger.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogFilter {
    enabled: [bool; CATEGORIES.len()],
}

impl LogFilter {
    /// `logging_on` as passed to fmi2Instantiate: every category or none, except that call
    /// tracing (logAll) must be asked for by name, or a debug run would drown in it.
    pub fn new(logging_on: bool) -> Self {
        let mut enabled = [logging_on; CATEGORIES.len()];
        enabled[Category::All as usize] = false;
        LogFilter { enabled }
    }

    /// fmi2SetDebugLogging: no categories means all of them.
    pub fn set(&mut self, logging_on: bool, categories: &[&str]) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled = [logging_on; CATEGORIES.len()];
            return Ok(());
        }
        let mut indices = Vec::with_capacity(categories.len());
        for name in categories {
            let i = CATEGORIES.iter().position(|c| c.name == *name).ok_or_else(|| {
                let known: Vec<_> = CATEGORIES.iter().map(|c| c.name).collect();
                format!("unknown log category {name:?}; the declared ones are {}", known.join(", "))
            })?;
            indices.push(i);
        }
        for i in indices {
            self.enabled[i] = logging_on;
        }
        Ok(())
    }

    /// Errors and fatal errors always reach the importer: a user must learn why a call
    /// failed even with debug logging off.
    pub fn passes(&self, category: Category) -> bool {
        matches!(category, Category::StatusError | Category::StatusFatal) || self.enabled[category as usize]
    }
}

/// The logger's message is a printf format: a literal '%' must be doubled.
pub fn escape_percent(message: &str) -> String {
    message.replace('%', "%%")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_is_doubled() {
        assert_eq!(escape_percent("overshoot 9.7 % at 100%"), "overshoot 9.7 %% at 100%%");
    }

    #[test]
    fn filter_follows_set_debug_logging() {
        let mut f = LogFilter::new(false);
        assert!(!f.passes(Category::Events));
        assert!(f.passes(Category::StatusError), "errors are never silenced");
        assert!(!LogFilter::new(true).passes(Category::All), "call tracing is opt-in");
        assert!(LogFilter::new(true).passes(Category::Events));
        f.set(true, &["logEvents"]).unwrap();
        assert!(f.passes(Category::Events) && !f.passes(Category::All));
        f.set(true, &[]).unwrap();
        assert!(f.passes(Category::All));
        f.set(false, &["logAll"]).unwrap();
        assert!(!f.passes(Category::All) && f.passes(Category::Events));
        assert!(f.set(true, &["logNothing"]).unwrap_err().contains("logNothing"));
    }
}
