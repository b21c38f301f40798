-- wrk script: each connection polls a job's status and lists its assets, alternately, and the
-- job list now and then (what the web UI and scripted clients do while a job runs).
local job = os.getenv("LIVGO_JOB")
local paths = {"/api/v1/jobs/" .. job, "/api/v1/jobs/" .. job .. "/assets",
               "/api/v1/jobs/" .. job, "/api/v1/jobs/" .. job .. "/assets", "/api/v1/jobs"}
local n = 0
request = function()
  n = n + 1
  return wrk.format("GET", paths[(n % #paths) + 1])
end
