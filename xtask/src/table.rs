//! A CSV table as the Rust master writes it: a header, then one row of numbers per line.

use crate::env::Result;

pub struct Table {
    pub csv: String,
    pub header: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

impl Table {
    pub fn parse(csv: String) -> Result<Self> {
        let mut lines = csv.lines();
        let header: Vec<String> = lines
            .next()
            .ok_or("empty CSV")?
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let mut columns = vec![Vec::new(); header.len()];
        for (n, l) in lines.enumerate() {
            for (i, f) in l.split(',').enumerate() {
                let v = f
                    .trim()
                    .parse::<f64>()
                    .map_err(|e| format!("CSV line {}: {f:?}: {e}", n + 2))?;
                if let Some(c) = columns.get_mut(i) {
                    c.push(v);
                }
            }
        }
        Ok(Self {
            csv,
            header,
            columns,
        })
    }
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let i = self
            .header
            .iter()
            .position(|h| h == name || h.rsplit('.').next() == Some(name))?;
        Some(&self.columns[i])
    }
}
