#!/usr/bin/env bash
# Install (if missing) and start Debian's PostgreSQL, then create the CI role and database.
# Role flipflow / password flipflow-ci may create databases (each test makes its own and drops it).
set -euo pipefail
if ! dpkg-query -W -f='${Status}' postgresql 2>/dev/null | grep -q "install ok installed" \
        || [ -z "$(ls /usr/lib/postgresql 2>/dev/null)" ]; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq && apt-get install -y -qq postgresql >/dev/null
fi
ver="$(ls /usr/lib/postgresql | sort -V | tail -1)"
if ! pg_lsclusters -h 2>/dev/null | grep -q .; then
    pg_createcluster "$ver" main >/dev/null
fi
cluster="$(pg_lsclusters -h | head -1 | awk '{print $1" "$2}')"
# shellcheck disable=SC2086
if ! pg_lsclusters -h | head -1 | grep -q online; then
    pg_ctlcluster $cluster start
fi
for _ in $(seq 1 30); do
    su postgres -c "psql -qtAc 'SELECT 1'" >/dev/null 2>&1 && break
    sleep 1
done
psql_su() { su postgres -c "psql -v ON_ERROR_STOP=1 -qtAc \"$1\""; }
# test-server setting (this is a throw-away CI server): no fsync wait per commit, the tests make many
# small transactions
psql_su "ALTER SYSTEM SET synchronous_commit = off" >/dev/null
psql_su "SELECT pg_reload_conf()" >/dev/null
if [ "$(psql_su "SELECT 1 FROM pg_roles WHERE rolname = 'flipflow'")" != "1" ]; then
    psql_su "CREATE ROLE flipflow LOGIN CREATEDB PASSWORD 'flipflow-ci'"
else
    psql_su "ALTER ROLE flipflow LOGIN CREATEDB PASSWORD 'flipflow-ci'"
fi
if [ "$(psql_su "SELECT 1 FROM pg_database WHERE datname = 'flipflow_ci'")" != "1" ]; then
    su postgres -c "createdb -O flipflow flipflow_ci"
fi
echo "PostgreSQL $ver running; role flipflow, database flipflow_ci"
