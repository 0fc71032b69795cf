// Talking to the service: the JSON headers (with the page's API key, if one is given) and one
// call that answers the body or throws an Error carrying the problem+json answer.
const $ = (id) => document.getElementById(id);

export function headers() {
  const result = { "Content-Type": "application/json", Accept: "application/json, application/problem+json" };
  const key = $("api-key").value;
  if (key) result["X-API-Key"] = key;
  return result;
}

export async function api(method, path, body) {
  const response = await fetch(path, { method, headers: headers(), body: body ? JSON.stringify(body) : undefined });
  const data = await response.json().catch(() => null);
  if (!response.ok) {
    const problem = data || {};
    const error = new Error(`${problem.detail || response.statusText} (${problem.code || response.status})`);
    error.problem = problem;
    throw error;
  }
  return data;
}
