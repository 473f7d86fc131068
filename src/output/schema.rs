//! Arrow fields that carry their unit: the one place output columns are declared from.

use arrow_array::ArrayRef;
use arrow_schema::{ArrowError, DataType, Field, Schema};
use std::collections::HashMap;

/// A column named `name` (snake_case, unit last) of type `data_type`, with `unit` and
/// `description` in its field metadata. Units are SI symbols (`s`, `m`, `MPa`, `Hz`, `m/s`,
/// `um`, `y`, `1` for dimensionless counts and ratios).
pub fn column(
    name: &str,
    data_type: DataType,
    nullable: bool,
    unit: &str,
    description: &str,
) -> Field {
    debug_assert!(
        name.chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'),
        "column names are snake_case: {name}"
    );
    let metadata = HashMap::from([
        ("unit".to_string(), unit.to_string()),
        ("description".to_string(), description.to_string()),
    ]);
    Field::new(name, data_type, nullable).with_metadata(metadata)
}

/// A Float64 column with its unit (see [`column`]).
pub fn f64_col(name: &str, unit: &str, nullable: bool, description: &str) -> Field {
    column(name, DataType::Float64, nullable, unit, description)
}

/// A dimensionless column (unit `1`): indices, counts, ratios, probabilities.
pub fn dimensionless(name: &str, data_type: DataType, nullable: bool, description: &str) -> Field {
    column(name, data_type, nullable, "1", description)
}

/// The arrays of a batch in the order of `schema`'s fields, from (column name, array) pairs:
/// a table writer names its columns instead of relying on their position. A field without
/// an array, an array without a field or a name given twice is an error naming it.
pub fn arrays_by_name(
    schema: &Schema,
    named: Vec<(String, ArrayRef)>,
) -> Result<Vec<ArrayRef>, ArrowError> {
    let given = named.len();
    let mut by_name: HashMap<String, ArrayRef> = HashMap::with_capacity(given);
    for (name, array) in named {
        if by_name.insert(name.clone(), array).is_some() {
            return Err(ArrowError::SchemaError(format!(
                "column `{name}` given twice"
            )));
        }
    }
    let arrays = schema
        .fields()
        .iter()
        .map(|f| {
            by_name.remove(f.name()).ok_or_else(|| {
                ArrowError::SchemaError(format!("no array for column `{}`", f.name()))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(extra) = by_name.keys().next() {
        return Err(ArrowError::SchemaError(format!(
            "column `{extra}` is not in the schema"
        )));
    }
    Ok(arrays)
}
